// quadric_accuracy: analytic primitives against tessellated Embree triangles, for the
// unit sphere (the core's analytic "sphere", and plugin quadrics' ellipsoid a = b = c = 1)
// and the ellipsoid a = 1.5, b = 1, c = 0.6 (plugin quadrics), each against UV-sphere
// meshes of the same surface at 8, 32, 128 and 512 segments: time per ray and geometric
// error of the hits, on the same rays.
//
// Conditions (printed): one thread (a plain loop, no TBB); 200000 rays per surface from
// random points of the sphere of radius 6 around the origin towards random points of the
// surface's bounding box (fixed seed: the same rays for every variant of a surface); each
// scene is built by loadSceneJson from an inline JSON dict; each ray goes through
// scene->embree->intersect (rtcIntersect1) and, when it hits, shape->surfaceHit, as the
// renderer does. Time per ray: the median of 5 runs over all rays (hits and misses), in
// nanoseconds of the thread's CPU time (CLOCK_THREAD_CPUTIME_ID).
//
// Error, over the hits: the exact distance of the float hit point from the true surface
// (sphere: | |p| - 1 |; ellipsoid: |p - q| with q its nearest point, found by bisection on
// the Lagrange parameter, Eberly's method), mean and max; the angle between the hit's
// shading normal (ns) and the true normal at q, mean and max, in degrees, and the same for the
// geometric normal (ng: the facet's own for meshes; on a sphere the Phong normal of a
// mesh with exact vertex normals is exactly radial, so only ng shows the facets). "silh." counts rays
// whose hit/miss differs from the analytic shape's.
//
// Meshes: n segments around z, n/2 rings from pole to pole (n (n/2 - 1) * 2 triangles),
// vertices on the surface, exact per-vertex normals (Phong-interpolated by TriangleMesh).
//
// Prints a table and, as its last line, one JSON object. Plot: plot.py.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "core/loader/scene_loader.h"

namespace {

using namespace lancer;
using Json = nlohmann::ordered_json;

constexpr int kRuns = 5, kRays = 200000;
constexpr int kSegments[] = {8, 32, 128, 512};

double threadSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

struct Rays {
  std::vector<Vec3f> origins, directions;
};

Rays makeRays(const Vec3d& semiAxes, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(-1, 1);
  Rays r;
  for (int i = 0; i < kRays; ++i) {
    Vec3d from = normalize(Vec3d(g(rng), g(rng), g(rng))) * 6.0;
    Vec3d to = Vec3d(u(rng), u(rng), u(rng)) * semiAxes;
    r.origins.push_back(Vec3f(from));
    r.directions.push_back(Vec3f(normalize(to - from)));
  }
  return r;
}

// Nearest point of the ellipsoid sum (x_i / e_i)^2 = 1 to p (all e_i > 0): q_i =
// e_i^2 p_i / (t + e_i^2) with t the root of sum (e_i p_i / (t + e_i^2))^2 = 1 that exceeds
// -min e_i^2 (Eberly, "Distance from a point to an ellipse, an ellipsoid, or a
// hyperellipsoid"), found by bisection. Points on the axes are nudged by 1e-300: harmless.
Vec3d nearestOnEllipsoid(const Vec3d& p, const Vec3d& e) {
  auto f = [&](double t) {
    double s = 0;
    for (int i = 0; i < 3; ++i) {
      double r = e[i] * p[i] / (t + e[i] * e[i]);
      s += r * r;
    }
    return s - 1;
  };
  double emin = std::min(e.x, std::min(e.y, e.z));
  double lo = -emin * emin + 1e-300, hi = length(p) * std::max(e.x, std::max(e.y, e.z)) + 1;
  if (f(lo) < 0) lo = -emin * emin * (1 - 1e-15);
  for (int it = 0; it < 200; ++it) {
    double mid = 0.5 * (lo + hi);
    if (mid == lo || mid == hi) break;
    (f(mid) > 0 ? lo : hi) = mid;
  }
  double t = 0.5 * (lo + hi);
  Vec3d q;
  for (int i = 0; i < 3; ++i) q[i] = e[i] * e[i] * p[i] / (t + e[i] * e[i]);
  return q;
}

Json meshJson(const Vec3d& e, int n) {
  int rings = n / 2;
  Json v = Json::array(), nr = Json::array(), idx = Json::array();
  for (int j = 0; j <= rings; ++j) {
    double theta = M_PI * j / rings;
    for (int i = 0; i < n; ++i) {
      double phi = 2 * M_PI * i / n;
      Vec3d s(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      Vec3d p = s * e, nn = normalize(s / e);
      for (int k = 0; k < 3; ++k) v.push_back(p[k]), nr.push_back(nn[k]);
    }
  }
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < n; ++i) {
      int a = j * n + i, b = j * n + (i + 1) % n, c = a + n, d = b + n;
      if (j > 0) idx.push_back(a), idx.push_back(c), idx.push_back(b);          // skip the pole's
      if (j < rings - 1) idx.push_back(b), idx.push_back(c), idx.push_back(d);  // degenerate halves
    }
  return {{"type", "mesh"}, {"vertices", v}, {"normals", nr}, {"indices", idx}};
}

struct Result {
  std::string surface, shape;
  int segments = 0;
  size_t triangles = 0;
  double nsPerRay = 0, meanDist = 0, maxDist = 0, meanDeg = 0, maxDeg = 0, meanNgDeg = 0, maxNgDeg = 0;
  int hits = 0, silhouette = 0;
};

Result run(const std::string& surface, const std::string& label, const Json& object, const Vec3d& e,
           const Rays& rays, std::vector<char>* reference, int segments) {
  Json scene = {{"lancer", 1}, {"objects", Json::array({object})}};
  auto s = loadSceneJson(scene, label, ".");
  const Shape& shape = *s->objects[0].shape;
  Result r;
  r.surface = surface;
  r.shape = label;
  r.segments = segments;
  r.triangles = segments ? size_t(segments) * (segments / 2 - 1) * 2 : 0;
  std::vector<double> times;
  std::vector<char> hit(rays.origins.size());
  for (int run = 0; run < kRuns; ++run) {
    double sink = 0;
    double t0 = threadSeconds();
    for (size_t i = 0; i < rays.origins.size(); ++i) {
      Ray ray;
      ray.origin = rays.origins[i];
      ray.direction = rays.directions[i];
      RayHit rh;
      if (!s->embree->intersect(ray, rh)) continue;
      SurfaceHit h = shape.surfaceHit(ray, rh);
      sink += h.p.x;
    }
    times.push_back((threadSeconds() - t0) / double(rays.origins.size()) * 1e9);
    if (sink == 12345.678) std::printf(" ");  // keeps the loop's work observable
  }
  std::sort(times.begin(), times.end());
  r.nsPerRay = times[kRuns / 2];
  for (size_t i = 0; i < rays.origins.size(); ++i) {
    Ray ray;
    ray.origin = rays.origins[i];
    ray.direction = rays.directions[i];
    RayHit rh;
    hit[i] = s->embree->intersect(ray, rh);
    if (!reference->empty() && (*reference)[i] != hit[i]) ++r.silhouette;
    if (!hit[i]) continue;
    SurfaceHit h = shape.surfaceHit(ray, rh);
    Vec3d p(h.p), q = nearestOnEllipsoid(p, e), n = normalize(q / (e * e));
    double dist = length(p - q);
    auto angle = [&](const Vec3f& a) {
      return std::atan2(length(cross(Vec3d(a), n)), dot(Vec3d(a), n)) * 180 / M_PI;
    };
    double deg = angle(h.ns), ngDeg = angle(h.ng);
    ++r.hits;
    r.meanNgDeg += ngDeg, r.maxNgDeg = std::max(r.maxNgDeg, ngDeg);
    r.meanDist += dist, r.maxDist = std::max(r.maxDist, dist);
    r.meanDeg += deg, r.maxDeg = std::max(r.maxDeg, deg);
  }
  if (r.hits) r.meanDist /= r.hits, r.meanDeg /= r.hits, r.meanNgDeg /= r.hits;
  if (reference->empty()) *reference = hit;  // the first (analytic) shape is the reference
  return r;
}

void print(const Result& r) {
  std::printf("%-10s %-22s %9zu %8.1f %10.3g %10.3g %9.3g %9.3g %9.3g %9.3g %7d %6d\n", r.surface.c_str(),
              r.shape.c_str(), r.triangles, r.nsPerRay, r.meanDist, r.maxDist, r.meanDeg, r.maxDeg,
              r.meanNgDeg, r.maxNgDeg, r.hits, r.silhouette);
  std::fflush(stdout);
}

}  // namespace

int main() {
  std::printf(
      "quadric_accuracy: 1 thread, %d rays per surface (seeded), median of %d runs, thread CPU time\n", kRays,
      kRuns);
  std::printf("%-10s %-22s %9s %8s %10s %10s %9s %9s %9s %9s %7s %6s\n", "surface", "shape", "triangles",
              "ns/ray", "mean dist", "max dist", "mean ns", "max ns", "mean ng", "max ng", "hits", "silh.");
  std::vector<Result> all;
  struct Surface {
    const char* name;
    Vec3d e;
  };
  for (const Surface& sf : {Surface{"sphere", {1, 1, 1}}, Surface{"ellipsoid", {1.5, 1, 0.6}}}) {
    Rays rays = makeRays(sf.e, 2024);
    std::vector<char> reference;
    Json quadric = {{"type", "quadric"}, {"kind", "ellipsoid"}, {"a", sf.e.x}, {"b", sf.e.y}, {"c", sf.e.z}};
    all.push_back(run(sf.name, "quadric ellipsoid", quadric, sf.e, rays, &reference, 0));
    print(all.back());
    if (std::string(sf.name) == "sphere") {
      all.push_back(
          run(sf.name, "core sphere", Json{{"type", "sphere"}, {"radius", 1}}, sf.e, rays, &reference, 0));
      print(all.back());
    }
    for (int n : kSegments) {
      all.push_back(
          run(sf.name, "mesh " + std::to_string(n) + " seg", meshJson(sf.e, n), sf.e, rays, &reference, n));
      print(all.back());
    }
  }
  Json out = {{"benchmark", "quadric_accuracy"},
              {"threads", 1},
              {"rays", kRays},
              {"runs", kRuns},
              {"results", Json::array()}};
  for (const Result& r : all)
    out["results"].push_back({{"surface", r.surface},
                              {"shape", r.shape},
                              {"segments", r.segments},
                              {"triangles", r.triangles},
                              {"ns_per_ray", r.nsPerRay},
                              {"mean_dist", r.meanDist},
                              {"max_dist", r.maxDist},
                              {"mean_normal_deg", r.meanDeg},
                              {"max_normal_deg", r.maxDeg},
                              {"mean_ng_deg", r.meanNgDeg},
                              {"max_ng_deg", r.maxNgDeg},
                              {"hits", r.hits},
                              {"silhouette", r.silhouette}});
  std::printf("%s\n", out.dump().c_str());
  return 0;
}
