// torus_accuracy: the analytic torus (plugin algebraic, a quartic solved in double)
// against tessellated Embree triangles at several resolutions, and the implicit torus
// (plugin implicit, sphere tracing its exact distance) at several tolerances: time per
// ray and geometric error of the hits, on the same rays.
//
// Conditions (printed): one thread (a plain loop, no TBB), the torus R = 1, r = 0.25 about
// z at the origin, 256 x 256 pinhole rays from (0, -3.2, 2.2) towards the origin (fov 38
// degrees), each run traces every ray through EmbreeScene::intersect (rtcIntersect1)
// and builds the SurfaceHit of each hit (Shape::surfaceHit), as the renderer does. Time
// per ray: the median of 5 runs over all rays (hits and misses), in nanoseconds of the
// thread's CPU time (CLOCK_THREAD_CPUTIME_ID), which other processes sharing the
// machine inflate less than wall time.
//
// Error, over the rays that hit: the exact distance of the (float) hit point from the
// true torus, | sqrt((rho - R)^2 + z^2) - r |, mean and max; the angle between the hit's
// shading normal and the true normal at the nearest point of the torus, mean and max in
// degrees. Silhouette: rays that hit the mesh but not the torus or the reverse, counted
// against the analytic shape.
//
// Meshes: a (u, v) grid of nu x nv quads (nu = 2 nv around z, nv around the tube), two
// triangles each, vertices on the torus, per-vertex normals exact (the mesh's own Phong
// interpolation), built in memory as lancer's TriangleMesh. Implicit: the expression
// sqrt((sqrt(x*x + y*y) - 1)^2 + z*z) - 0.25, an exact distance (lipschitz 1).
//
// Prints a table and, as its last line, one JSON object. Plot: plot.py.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/geometry/triangle_mesh.h"
#include "core/plugin/build_context.h"

namespace {

using namespace lancer;
double threadSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

constexpr double kR = 1, kr = 0.25;
constexpr int kRuns = 5;

struct Rays {
  Vec3f origin;
  std::vector<Vec3f> directions;
};

Rays cameraRays(int width, int height) {
  Rays rays;
  Vec3d eye(0, -3.2, 2.2), forward = normalize(-eye), right = normalize(cross(forward, Vec3d(0, 0, 1)));
  Vec3d up = cross(right, forward);
  double half = std::tan(19 * M_PI / 180);
  rays.origin = Vec3f(eye);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      double sx = (2 * (x + 0.5) / width - 1) * half, sy = (1 - 2 * (y + 0.5) / height) * half;
      rays.directions.push_back(Vec3f(normalize(forward + right * sx + up * sy)));
    }
  return rays;
}

double torusDistance(Vec3d p) { return std::hypot(std::hypot(p.x, p.y) - kR, p.z) - kr; }
Vec3d torusNormal(Vec3d p) {
  double rho = std::hypot(p.x, p.y);
  return normalize(p - Vec3d(p.x * kR / rho, p.y * kR / rho, 0));
}

struct Result {
  std::string name, kind;
  double param = 0;  // triangles, or tolerance
  double nsPerRay = 0, meanError = 0, maxError = 0, meanNormalDeg = 0, maxNormalDeg = 0;
  long hits = 0, silhouette = 0;
};

// Traces every ray (timed, median of kRuns), then measures the hits once.
Result measure(Shape& shape, const Rays& rays, const std::vector<char>* reference,
               std::vector<char>* hitMask) {
  EmbreeScene embree;
  shape.attach(embree, ~0u);
  embree.commit();
  std::vector<double> times;
  std::vector<SurfaceHit> hits(rays.directions.size());
  std::vector<char> hit(rays.directions.size());
  for (int run = 0; run < kRuns; ++run) {
    double start = threadSeconds();
    for (size_t i = 0; i < rays.directions.size(); ++i) {
      Ray ray;
      ray.origin = rays.origin;
      ray.direction = rays.directions[i];
      RayHit rh;
      hit[i] = embree.intersect(ray, rh);
      if (hit[i]) hits[i] = shape.surfaceHit(ray, rh);
    }
    times.push_back(threadSeconds() - start);
  }
  std::sort(times.begin(), times.end());
  Result r;
  r.nsPerRay = times[kRuns / 2] / double(rays.directions.size()) * 1e9;
  double sumE = 0, sumN = 0;
  for (size_t i = 0; i < hits.size(); ++i) {
    if (reference && hit[i] != (*reference)[i]) ++r.silhouette;
    if (!hit[i]) continue;
    ++r.hits;
    Vec3d p(hits[i].p);
    double e = std::abs(torusDistance(p));
    Vec3d ns(hits[i].ns), truth = torusNormal(p);
    double n = std::atan2(length(cross(ns, truth)), dot(ns, truth)) * 180 / M_PI;
    sumE += e;
    sumN += n;
    r.maxError = std::max(r.maxError, e);
    r.maxNormalDeg = std::max(r.maxNormalDeg, n);
  }
  r.meanError = r.hits ? sumE / double(r.hits) : 0;
  r.meanNormalDeg = r.hits ? sumN / double(r.hits) : 0;
  if (hitMask) *hitMask = hit;
  return r;
}

std::unique_ptr<Shape> torusMesh(int nu, int nv) {
  MeshData m;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
      Vec3d n(std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v));
      m.positions.push_back(Vec3f(Vec3d(kR * std::cos(u), kR * std::sin(u), 0) + n * kr));
      m.normals.push_back(Vec3f(n));
    }
  auto id = [&](int i, int j) { return uint32_t((i % nu) * nv + (j % nv)); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {  // counter-clockwise seen from outside (du x dv outward)
      m.indices.insert(m.indices.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.indices.insert(m.indices.end(), {id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return std::make_unique<TriangleMesh>(std::move(m), Transform(), "torus mesh");
}

}  // namespace

int main() {
  BuildContext context("torus_accuracy", ".");
  auto create = [&](const char* json) {
    return context.create<Shape>(TypeCategory::Shape, Params(Json::parse(json), "torus_accuracy", "shape"));
  };
  Rays rays = cameraRays(256, 256);
  std::printf("torus_accuracy: R %g, r %g; %zu rays from (0,-3.2,2.2) (fov 38), 1 thread, "
              "median of %d runs (thread CPU time)\n\n",
              kR, kr, rays.directions.size(), kRuns);
  std::vector<Result> results;
  std::vector<char> reference;
  auto analytic = create(R"({"type":"torus"})");
  Result a = measure(*analytic, rays, nullptr, &reference);
  a.name = "torus (analytic quartic)";
  a.kind = "analytic";
  results.push_back(a);
  for (int nv : {6, 12, 24, 48, 96, 192, 384, 768}) {
    auto mesh = torusMesh(2 * nv, nv);
    Result r = measure(*mesh, rays, &reference, nullptr);
    r.kind = "mesh";
    r.param = 2.0 * (2 * nv) * nv;
    r.name = "mesh " + std::to_string(2 * nv) + "x" + std::to_string(nv);
    r.name += " (" + std::to_string(long(r.param)) + " tris)";
    results.push_back(r);
  }
  for (double tol : {1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
    char json[400];
    std::snprintf(json, sizeof json,
                  R"({"type":"implicit","expression":"sqrt((sqrt(x*x + y*y) - 1)^2 + z*z) - 0.25",)"
                  R"("lipschitz":1,"tolerance":%g,"bounds":{"min":[-1.3,-1.3,-0.3],"max":[1.3,1.3,0.3]}})",
                  tol);
    auto implicit = create(json);
    Result r = measure(*implicit, rays, &reference, nullptr);
    r.kind = "implicit";
    r.param = tol;
    char name[64];
    std::snprintf(name, sizeof name, "implicit SDF, tolerance %g", tol);
    r.name = name;
    results.push_back(r);
  }
  std::printf("%-36s %10s %11s %11s %10s %10s %8s %6s\n", "shape", "ns/ray", "mean dist", "max dist",
              "mean n deg", "max n deg", "hits", "silh.");
  nlohmann::ordered_json out;
  out["benchmark"] = "torus_accuracy";
  out["rays"] = rays.directions.size();
  out["threads"] = 1;
  out["runs"] = kRuns;
  for (const Result& r : results) {
    std::printf("%-36s %10.1f %11.3g %11.3g %10.3g %10.3g %8ld %6ld\n", r.name.c_str(), r.nsPerRay,
                r.meanError, r.maxError, r.meanNormalDeg, r.maxNormalDeg, r.hits, r.silhouette);
    out["results"].push_back({{"name", r.name}, {"kind", r.kind}, {"param", r.param},
                              {"ns_per_ray", r.nsPerRay},
                              {"mean_distance", r.meanError}, {"max_distance", r.maxError},
                              {"mean_normal_deg", r.meanNormalDeg}, {"max_normal_deg", r.maxNormalDeg},
                              {"hits", r.hits}, {"silhouette_mismatches", r.silhouette}});
  }
  std::printf("\n%s\n", out.dump().c_str());
  return 0;
}
