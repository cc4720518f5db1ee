// Embree's curve kinds against each other and against tessellated hair, on the same strands:
// a fur groom (plugins/hair/groom.h, style "fur") on scenes/data/ball.obj. For each kind,
// the Embree build time, Embree's memory, and the time of one closest-hit query per pixel
// of a 512 x 512 pinhole view (2 threads, best of 3 passes; no shading). The reference image
// is round Catmull-Rom curves (what scenes use by default); `differ` counts the pixels whose
// hit or miss differs from it, `depth` the mean |t - t_ref| where both hit.
//
// Kinds: round and flat Catmull-Rom, round B-spline and Bezier (the same curve converted),
// round linear, and tubes of 6 and 3 sides (triangles between rings of the polyline's
// points, radius as the strand's). Prints a table; the last line is one JSON object.
//
//   lancer_bench_hair_curves [--strands N] [--segments N]
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "core/geometry/curves.h"
#include "core/geometry/embree_scene.h"
#include "core/params/params.h"
#include "core/plugin/build_context.h"
#include "core/sampling/warps.h"
#include "plugins/hair/groom.h"
#include "plugins/hair/strand_curves.h"

using namespace lancer;

namespace {

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

struct Kind {
  std::string name;
  double buildS = 0, traceS = 1e30;
  int64_t bytes = 0;
  std::vector<float> t;
  long differ = 0;
  double depth = 0;
};

// The strands as curves of one basis, built as the shape builds them (strand_curves.h),
// radii tapered 0.006 -> 0.001.
void addCurves(EmbreeScene& scene, const hair::Strands& s, CurveBasis basis, CurveType type) {
  std::vector<CurveVertex> polyline(s.points.size());
  size_t first = 0;
  for (uint32_t n : s.counts) {
    for (uint32_t i = 0; i < n; ++i) {
      polyline[first + i].p = s.points[first + i];
      polyline[first + i].radius = float(0.006 + (0.001 - 0.006) * double(i) / (n - 1));
    }
    first += n;
  }
  hair::StrandCurves c = hair::strandCurves(basis, s.counts, polyline);
  scene.addCurves(basis, type, c.points, c.segments, nullptr, ~0u);
}

// Tubes of `sides` sides along each polyline.
void addTubes(EmbreeScene& scene, const hair::Strands& s, int sides) {
  std::vector<Vec3f> positions;
  std::vector<uint32_t> indices;
  size_t first = 0;
  for (uint32_t n : s.counts) {
    uint32_t base = uint32_t(positions.size());
    for (uint32_t i = 0; i < n; ++i) {
      Vec3f p = s.points[first + i];
      Vec3f t = normalize(s.points[first + std::min(i + 1, n - 1)] - s.points[first + (i > 0 ? i - 1 : 0)]);
      Frame f(t);
      float r = float(0.006 + (0.001 - 0.006) * double(i) / (n - 1));
      for (int k = 0; k < sides; ++k) {
        float a = 2 * kPi * float(k) / float(sides);
        positions.push_back(p + (f.s * std::cos(a) + f.t * std::sin(a)) * r);
      }
    }
    for (uint32_t i = 0; i + 1 < n; ++i)
      for (int k = 0; k < sides; ++k) {
        uint32_t a = base + i * sides + uint32_t(k), b = base + i * sides + uint32_t((k + 1) % sides);
        uint32_t c = a + uint32_t(sides), d = b + uint32_t(sides);
        indices.insert(indices.end(), {a, b, d, a, d, c});
      }
    first += n;
  }
  scene.addTriangles(positions, indices, ~0u);
}

}  // namespace

int main(int argc, char** argv) {
  int strands = 30000, segments = 8;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--strands")) strands = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--segments")) segments = std::atoi(argv[i + 1]);
  }
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  BuildContext context("bench", LANCER_SOURCE_DIR);
  Json groom = {{"surface", {{"type", "mesh"}, {"file", "scenes/data/ball.obj"}}},
                {"style", "fur"},
                {"count", strands},
                {"length", 0.28},
                {"segments", segments},
                {"seed", 2}};
  auto start = std::chrono::steady_clock::now();
  hair::Strands s = hair::growGroom(Params(groom, "bench", "groom"), context, nullptr);
  double groomS = seconds(start);

  const int W = 512, H = 512;
  std::vector<Ray> rays(size_t(W) * H);
  Vec3f eye(0, 0.9f, 4.2f), w = normalize(Vec3f(0, 0, 0) - eye), r = normalize(cross(w, Vec3f(0, 1, 0))),
                         u = cross(r, w);
  float half = std::tan(radians(34.0f) / 2);
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      Ray& ray = rays[size_t(j) * W + size_t(i)];
      ray.origin = eye;
      ray.direction = normalize(w + r * ((2 * (i + 0.5f) / W - 1) * half) + u * ((1 - 2 * (j + 0.5f) / H) * half));
    }

  std::vector<Kind> kinds;
  auto measure = [&](const std::string& name, auto add) {
    Kind k;
    k.name = name;
    EmbreeScene scene;
    add(scene);
    auto t0 = std::chrono::steady_clock::now();
    scene.commit();
    k.buildS = seconds(t0);
    k.bytes = scene.memoryBytes();
    k.t.assign(rays.size(), -1);
    for (int pass = 0; pass < 3; ++pass) {
      auto t1 = std::chrono::steady_clock::now();
      tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 4096), [&](const tbb::blocked_range<size_t>& b) {
        for (size_t i = b.begin(); i != b.end(); ++i) {
          RayHit hit;
          k.t[i] = scene.intersect(rays[i], hit) ? hit.t : -1;
        }
      });
      k.traceS = std::min(k.traceS, seconds(t1));
    }
    kinds.push_back(std::move(k));
  };
  measure("round catmull_rom", [&](EmbreeScene& e) { addCurves(e, s, CurveBasis::CatmullRom, CurveType::Round); });
  measure("flat catmull_rom", [&](EmbreeScene& e) { addCurves(e, s, CurveBasis::CatmullRom, CurveType::Flat); });
  measure("round bspline", [&](EmbreeScene& e) { addCurves(e, s, CurveBasis::BSpline, CurveType::Round); });
  measure("round bezier", [&](EmbreeScene& e) { addCurves(e, s, CurveBasis::Bezier, CurveType::Round); });
  measure("round linear", [&](EmbreeScene& e) { addCurves(e, s, CurveBasis::Linear, CurveType::Round); });
  measure("flat linear", [&](EmbreeScene& e) { addCurves(e, s, CurveBasis::Linear, CurveType::Flat); });
  measure("tubes, 6 sides", [&](EmbreeScene& e) { addTubes(e, s, 6); });
  measure("tubes, 3 sides", [&](EmbreeScene& e) { addTubes(e, s, 3); });

  const Kind& ref = kinds[0];
  std::printf("hair curves: %d strands x %d segments (fur groom on ball.obj, grown in %.2f s), %dx%d rays, 2 threads\n",
              strands, segments, groomS, W, H);
  std::printf("%-20s %9s %10s %10s %11s %9s %10s\n", "kind", "build s", "MB", "trace ms", "vs round", "differ", "depth");
  std::string json = "{\"strands\": " + std::to_string(strands) + ", \"segments\": " + std::to_string(segments) +
                     ", \"groom_s\": " + std::to_string(groomS) + ", \"kinds\": [";
  for (size_t i = 0; i < kinds.size(); ++i) {
    Kind& k = kinds[i];
    double sum = 0;
    long both = 0;
    for (size_t p = 0; p < rays.size(); ++p) {
      bool a = k.t[p] >= 0, b = ref.t[p] >= 0;
      if (a != b) ++k.differ;
      if (a && b) sum += std::abs(k.t[p] - ref.t[p]), ++both;
    }
    k.depth = both ? sum / both : 0;
    std::printf("%-20s %9.3f %10.1f %10.2f %10.2fx %9ld %10.2e\n", k.name.c_str(), k.buildS, k.bytes / 1e6,
                k.traceS * 1e3, k.traceS / ref.traceS, k.differ, k.depth);
    json += std::string(i ? ", " : "") + "{\"kind\": \"" + k.name + "\", \"build_s\": " + std::to_string(k.buildS) +
            ", \"bytes\": " + std::to_string(k.bytes) + ", \"trace_s\": " + std::to_string(k.traceS) +
            ", \"differ\": " + std::to_string(k.differ) + ", \"depth\": " + std::to_string(k.depth) + "}";
  }
  std::printf("%s]}\n", json.c_str());
  return 0;
}
