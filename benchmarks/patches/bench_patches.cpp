// The Newell teapot three ways: bezier_patch with Newton refinement at several bounding-sphere
// sizes (max_sphere_radius), bezier_patch without Newton (the sphere-hit estimate) at several
// sizes, and Embree triangles from tessellating the same patches on N x N grids (with the exact
// patch normals at the vertices, interpolated). Same rays for all (a 320 x 240 pinhole view),
// one thread, median of 5 passes.
//
// Error: every hit point is projected onto the true patch surface by a converged
// Gauss-Newton closest-point solve started from the hit's own patch parameters (the bezier
// hit's (u, v); for a triangle, the (u, v) of its vertices interpolated by the barycentrics):
// `dist` is |hit - foot point|, `n err` the angle between the hit's shading normal and the true
// normal there. `miss` counts rays whose hit/miss differs from the reference (bezier, Newton,
// max_sphere_radius 0.01). Prints a table; the last line is one JSON object.
//
//   lancer_bench_patches [--quick]     (then: python benchmarks/patches/plot.py LOG PNG)
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "core/geometry/triangle_mesh.h"
#include "core/plugin/build_context.h"
#include "plugins/patches/bezier.h"
#include "plugins/patches/patch_file.h"

using namespace lancer;

namespace {

const std::string kTeapot = std::string(LANCER_SOURCE_DIR) + "/scenes/data/teapot.patches";

struct Row {
  explicit Row(std::string m = "", double p = 0) : method(std::move(m)), param(p) {}
  std::string method;
  double param = 0;
  std::string size;  // primitives of the representation
  double buildMs = 0, nsPerRay = 0;
  int hits = 0, mismatches = 0;
  double meanDist = 0, maxDist = 0, meanNormal = 0, maxNormal = 0;
};

struct HitRecord {
  bool hit = false;
  float t = 0;
  uint32_t patch = 0;
  Vec2f uv;
  Vec3f p, ns;
};

// Closest point of a patch to p, by Gauss-Newton on (P - p).Pu = (P - p).Pv = 0 from (u, v).
Vec3d footPoint(const bezier::Patch& P, const Vec3d& p, double& u, double& v) {
  for (int k = 0; k < 40; ++k) {
    bezier::Eval e = bezier::evaluate(P, u, v);
    Vec3d r = e.p - p;
    double a11 = dot(e.du, e.du), a12 = dot(e.du, e.dv), a22 = dot(e.dv, e.dv);
    double b1 = -dot(r, e.du), b2 = -dot(r, e.dv), det = a11 * a22 - a12 * a12;
    if (!(det > 1e-30 * (a11 * a22))) break;
    double su = (b1 * a22 - b2 * a12) / det, sv = (a11 * b2 - a12 * b1) / det;
    u = std::clamp(u + su, 0.0, 1.0);
    v = std::clamp(v + sv, 0.0, 1.0);
    if (std::abs(su) + std::abs(sv) < 1e-15) break;
  }
  return bezier::point(P, u, v);
}

std::vector<Ray> cameraRays(int width, int height) {
  Vec3d eye{2.5, -8.5, 5.0}, at{0.2, 0, 1.4}, up{0, 0, 1};
  Vec3d w = normalize(at - eye), r = normalize(cross(w, up)), u = cross(r, w);
  double half = std::tan(34.0 * M_PI / 360.0);  // fov 34 degrees across the smaller side
  std::vector<Ray> rays;
  for (int j = 0; j < height; ++j)
    for (int i = 0; i < width; ++i) {
      double x = (2 * (i + 0.5) / width - 1) * half * width / height, y = (1 - 2 * (j + 0.5) / height) * half;
      Ray ray;
      ray.origin = Vec3f(eye);
      ray.direction = Vec3f(normalize(w + r * x + u * y));
      rays.push_back(ray);
    }
  return rays;
}

// Traces all rays through the shape (intersect + surfaceHit): median of `repeats` passes.
double timeShape(const Shape& shape, const EmbreeScene& scene, const std::vector<Ray>& rays, int repeats,
                 uint32_t trianglesPerPatch, std::vector<HitRecord>& out) {
  std::vector<double> times;
  out.assign(rays.size(), {});
  for (int rep = 0; rep < repeats; ++rep) {
    auto start = std::chrono::steady_clock::now();
    for (size_t i = 0; i < rays.size(); ++i) {
      RayHit rh;
      HitRecord& h = out[i];
      h.hit = scene.intersect(rays[i], rh);
      if (!h.hit) continue;
      SurfaceHit s = shape.surfaceHit(rays[i], rh);
      h = {true, rh.t, trianglesPerPatch ? rh.primId / trianglesPerPatch : rh.primId, s.uv, s.p, s.ns};
    }
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2] / double(rays.size()) * 1e9;
}

void measureErrors(const std::vector<bezier::Patch>& patches, const std::vector<HitRecord>& hits,
                   const std::vector<HitRecord>& reference, Row& row) {
  double sumD = 0, sumN = 0;
  for (size_t i = 0; i < hits.size(); ++i) {
    if (hits[i].hit != reference[i].hit) ++row.mismatches;
    if (!hits[i].hit) continue;
    ++row.hits;
    const HitRecord& h = hits[i];
    double u = std::clamp(double(h.uv.x), 0.0, 1.0), v = std::clamp(double(h.uv.y), 0.0, 1.0);
    const bezier::Patch& P = patches[h.patch];
    Vec3d foot = footPoint(P, Vec3d(h.p), u, v);
    double d = length(foot - Vec3d(h.p));
    Vec3d n = bezier::normal(P, u, v, 1.0);
    double angle = std::acos(std::clamp(dot(n, normalize(Vec3d(h.ns))), -1.0, 1.0)) * 180 / M_PI;
    sumD += d, sumN += angle;
    row.maxDist = std::max(row.maxDist, d);
    row.maxNormal = std::max(row.maxNormal, angle);
  }
  row.meanDist = row.hits ? sumD / row.hits : 0;
  row.meanNormal = row.hits ? sumN / row.hits : 0;
}

MeshData tessellate(const std::vector<bezier::Patch>& patches, int n) {
  MeshData m;
  for (const bezier::Patch& P : patches) {
    uint32_t base = uint32_t(m.positions.size());
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        double u = double(i) / n, v = double(j) / n;
        m.positions.push_back(Vec3f(bezier::point(P, u, v)));
        m.normals.push_back(Vec3f(bezier::normal(P, u, v, 1.0)));
        m.uvs.push_back({float(u), float(v)});
      }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        uint32_t a = base + j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;  // ccw in (u, v)
        m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
      }
  }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const int threads = 1, repeats = quick ? 1 : 5, width = quick ? 160 : 320, height = quick ? 120 : 240;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  std::vector<bezier::Patch> patches = readPatchFile(kTeapot, "teapot.patches");
  std::vector<Ray> rays = cameraRays(width, height);
  BuildContext context("bench", LANCER_SOURCE_DIR);

  auto bezierShape = [&](double radius, bool newton, int depth) {
    Json j = {{"type", "bezier_patch"}, {"file", kTeapot}, {"max_sphere_radius", radius}, {"newton", newton},
              {"max_depth", depth}};
    return context.create<Shape>(TypeCategory::Shape, Params(j, "bench", "teapot"));
  };
  // Build time: the shape's own preprocessing (the sphere tree, or the tessellation) plus
  // Embree's BVH over it.
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count() * 1e3; };
  auto run = [&](Shape& shape, uint32_t perPatch, Row& row, std::vector<HitRecord>& hits) {
    auto start = Clock::now();
    EmbreeScene scene;
    shape.attach(scene, kCameraRayMask);
    scene.commit();
    row.buildMs += ms(start);
    row.nsPerRay = timeShape(shape, scene, rays, repeats, perPatch, hits);
  };

  std::vector<HitRecord> reference, hits;
  {
    auto ref = bezierShape(0.01, true, 10);
    Row ignored;
    run(*ref, 0, ignored, reference);
  }
  std::vector<Row> rows;
  auto sizeOf = [](const Shape& s) {  // "... (32 patches, N bounding spheres, depth D ...)"
    std::string d = s.describe();
    size_t a = d.find("patches, ") + 9, b = d.find(", newton");
    if (b == std::string::npos) b = d.find(", sphere");
    return d.substr(a, b - a);
  };
  for (double radius : {0.5, 0.2, 0.1, 0.05, 0.02, 0.01}) {
    Row row{"bezier_newton", radius};
    auto start = Clock::now();
    auto shape = bezierShape(radius, true, 10);
    row.buildMs = ms(start);
    row.size = sizeOf(*shape);
    run(*shape, 0, row, hits);
    measureErrors(patches, hits, reference, row);
    rows.push_back(row);
  }
  for (double radius : {0.2, 0.1, 0.05, 0.02, 0.01, 0.005}) {
    Row row{"bezier_spheres", radius};
    auto start = Clock::now();
    auto shape = bezierShape(radius, false, 10);
    row.buildMs = ms(start);
    row.size = sizeOf(*shape);
    run(*shape, 0, row, hits);
    measureErrors(patches, hits, reference, row);
    rows.push_back(row);
  }
  for (int n : {2, 4, 8, 16, 32, 64}) {
    Row row{"triangles", double(n)};
    auto start = Clock::now();
    TriangleMesh mesh(tessellate(patches, n), Transform(), "tessellated teapot");
    row.buildMs = ms(start);
    row.size = std::to_string(mesh.triangleCount()) + " triangles";
    run(mesh, uint32_t(2 * n * n), row, hits);
    measureErrors(patches, hits, reference, row);
    rows.push_back(row);
  }

  std::printf("Newell teapot (32 patches): %zu camera rays (%dx%d), %d thread, median of %d passes, Embree %s\n",
              rays.size(), width, height, threads, repeats, "3");
  std::printf("reference: bezier_patch, Newton, max_sphere_radius 0.01; %d rays hit it\n",
              int(std::count_if(reference.begin(), reference.end(), [](const HitRecord& h) { return h.hit; })));
  std::printf("%-15s %7s %-40s %9s %9s %6s %5s %10s %10s %9s %9s\n", "method", "param", "representation",
              "build ms", "ns/ray", "hits", "miss", "mean dist", "max dist", "mean n°", "max n°");
  for (const Row& r : rows)
    std::printf("%-15s %7g %-40s %9.1f %9.1f %6d %5d %10.3g %10.3g %9.3g %9.3g\n", r.method.c_str(), r.param,
                r.size.c_str(), r.buildMs, r.nsPerRay, r.hits, r.mismatches, r.meanDist, r.maxDist, r.meanNormal,
                r.maxNormal);
  std::printf("{\"benchmark\": \"patches_teapot\", \"rays\": %zu, \"threads\": %d, \"repeats\": %d, \"rows\": [",
              rays.size(), threads, repeats);
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    std::printf("%s{\"method\": \"%s\", \"param\": %g, \"size\": \"%s\", \"build_ms\": %.3f, \"ns_per_ray\": %.2f, "
                "\"hits\": %d, \"mismatches\": %d, \"mean_dist\": %.4g, \"max_dist\": %.4g, \"mean_normal_deg\": %.4g, "
                "\"max_normal_deg\": %.4g}",
                i ? ", " : "", r.method.c_str(), r.param, r.size.c_str(), r.buildMs, r.nsPerRay, r.hits, r.mismatches,
                r.meanDist, r.maxDist, r.meanNormal, r.maxNormal);
  }
  std::printf("]}\n");
}
