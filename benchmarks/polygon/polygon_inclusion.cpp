// polygon_inclusion: the cost of the seed's two point-in-polygon tests (3.1.2.3), crossing
// number against angle sum, as plugin quadrics' "polygon" uses them (polygon_inclusion.h),
// for n = 3, 8, 32 and 128 vertices, on a convex polygon (regular n-gon) and a non-convex
// one (a star: radii alternating 1 and 0.45; n = 3 has none).
//
// Conditions (printed): one thread; 2^18 points uniform in the polygon's bounding box (fixed
// seed, the same points for both tests); time per test: the median of 5 runs, thread CPU
// time. Then the whole ray query of the shape: a scene with the one polygon built by
// loadSceneJson (with "inclusion" set to each test), 2^18 rays straight down through the
// same points, scene->embree->intersect per ray (the BVH, the ray-plane step, the bounding
// rectangle test and the inclusion test). Agreement: the number of points, farther than
// 1e-9 from the boundary, where the two tests differ (expected 0).
//
// Prints a table and, as its last line, one JSON object.
#include "plugins/quadrics/polygon_inclusion.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "core/loader/scene_loader.h"

namespace {

using namespace lancer;
using polygon::Point2;
using Json = nlohmann::ordered_json;

constexpr int kRuns = 5, kPoints = 1 << 18;

double threadSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

std::vector<Point2> makePolygon(int n, bool star) {
  std::vector<Point2> v;
  for (int i = 0; i < n; ++i) {
    double a = 2 * M_PI * i / n, r = star && (i % 2) ? 0.45 : 1.0;
    v.push_back({r * std::cos(a), r * std::sin(a)});
  }
  return v;
}

template <typename Test>
double timeTest(const std::vector<Point2>& v, const std::vector<Point2>& pts, Test test, int& inside) {
  std::vector<double> times;
  for (int run = 0; run < kRuns; ++run) {
    int count = 0;
    double t0 = threadSeconds();
    for (const Point2& p : pts) count += test(v.data(), v.size(), p);
    times.push_back((threadSeconds() - t0) / double(pts.size()) * 1e9);
    inside = count;
  }
  std::sort(times.begin(), times.end());
  return times[kRuns / 2];
}

double timeRays(const std::vector<Point2>& v, const std::vector<Point2>& pts, const char* inclusion,
                int& hits) {
  Json verts = Json::array();
  for (const Point2& p : v) verts.push_back({p.x, p.y, 0.0});
  Json scene = {
      {"lancer", 1},
      {"objects", Json::array({{{"type", "polygon"}, {"vertices", verts}, {"inclusion", inclusion}}})}};
  auto s = loadSceneJson(scene, "polygon", ".");
  std::vector<double> times;
  for (int run = 0; run < kRuns; ++run) {
    int count = 0;
    double t0 = threadSeconds();
    for (const Point2& p : pts) {
      Ray ray;
      ray.origin = {float(p.x), float(p.y), 2};
      ray.direction = {0, 0, -1};
      RayHit rh;
      count += s->embree->intersect(ray, rh);
    }
    times.push_back((threadSeconds() - t0) / double(pts.size()) * 1e9);
    hits = count;
  }
  std::sort(times.begin(), times.end());
  return times[kRuns / 2];
}

}  // namespace

int main() {
  std::printf(
      "polygon_inclusion: 1 thread, %d points per polygon (seeded), median of %d runs, thread CPU time\n",
      kPoints, kRuns);
  std::printf("%5s %-7s %12s %12s %7s %12s %12s %8s %8s\n", "n", "shape", "crossing ns", "angle ns", "ratio",
              "ray cross ns", "ray angle ns", "inside", "disagree");
  Json results = Json::array();
  for (int n : {3, 8, 32, 128})
    for (bool star : {false, true}) {
      if (star && n < 8) continue;
      std::vector<Point2> v = makePolygon(n, star), pts;
      std::mt19937 rng(99);
      std::uniform_real_distribution<double> u(-1, 1);
      for (int i = 0; i < kPoints; ++i) pts.push_back({u(rng), u(rng)});
      int disagree = 0;
      for (const Point2& p : pts)
        if (polygon::boundaryDistance(v.data(), v.size(), p) > 1e-9 &&
            polygon::insideCrossing(v.data(), v.size(), p) != polygon::insideAngleSum(v.data(), v.size(), p))
          ++disagree;
      int insideA = 0, insideB = 0, hitsA = 0, hitsB = 0;
      double a = timeTest(v, pts, polygon::insideCrossing, insideA);
      double b = timeTest(v, pts, polygon::insideAngleSum, insideB);
      double ra = timeRays(v, pts, "crossing", hitsA), rb = timeRays(v, pts, "angle_sum", hitsB);
      const char* shape = star ? "star" : "convex";
      std::printf("%5d %-7s %12.1f %12.1f %7.1f %12.1f %12.1f %8d %8d\n", n, shape, a, b, b / a, ra, rb,
                  insideA, disagree);
      std::fflush(stdout);
      results.push_back({{"n", n},
                         {"shape", shape},
                         {"crossing_ns", a},
                         {"angle_sum_ns", b},
                         {"ratio", b / a},
                         {"ray_crossing_ns", ra},
                         {"ray_angle_sum_ns", rb},
                         {"inside", insideA},
                         {"inside_angle_sum", insideB},
                         {"ray_hits_crossing", hitsA},
                         {"ray_hits_angle_sum", hitsB},
                         {"disagreements", disagree}});
    }
  Json out = {{"benchmark", "polygon_inclusion"},
              {"threads", 1},
              {"points", kPoints},
              {"runs", kRuns},
              {"results", results}};
  std::printf("%s\n", out.dump().c_str());
  return 0;
}
