// csg_cost: what a CSG tree costs per ray, against its leaves alone.
//
// For each tree, the same rays (an orthographic grid over the tree's bounding box, from
// three view directions, all of them through the box) are traced four ways, on one thread:
//
//   csg embree       Embree intersect on a scene holding the csg object (one user
//                    geometry that classifies the ray against every leaf and combines).
//   leaves embree    Embree intersect on a scene holding the same leaves as separate
//                    objects (what the surfaces cost without the boolean operations).
//   csg crossings    Solid::crossings of the csg, in double (classification + combination).
//   leaf crossings   Solid::crossings of every leaf, summed (classification alone), so
//                    csg crossings - leaf crossings is the cost of the Roth combination.
//
// Also timed: surfaceHit on the csg's hits (the hit is re-classified, see csg.cpp).
// Trees: the lens (two spheres), chains of unions of 4 and 16 spheres, the drilled block
// with square drills (6 leaves: box, sphere, three boxes, sphere) and, if the quadrics
// plugin is there, with capped cylinder drills. Times are the best of --runs runs.
//
//   lancer_bench_csg [--size N] [--runs R]      (default 256 x 256 rays per view, 5 runs)
//
// Prints a table and, as its last line, one JSON object. Never asserts times.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/geometry/solid.h"
#include "core/loader/scene_loader.h"
#include "core/plugin/build_context.h"
#include "core/plugin/plugin_loader.h"
#include "core/plugin/registry.h"

using namespace lancer;

namespace {

using Clock = std::chrono::steady_clock;

struct Tree {
  std::string name;
  Json csg;                 // the csg object
  std::vector<Json> leaves;  // the same leaves as standalone objects
};

Json sphere(double x, double y, double z, double r) {
  return {{"type", "sphere"}, {"center", {x, y, z}}, {"radius", r}};
}
Json box(std::vector<double> lo, std::vector<double> hi) { return {{"type", "box"}, {"min", lo}, {"max", hi}}; }
Json cylinder(std::vector<double> axisRotation) {
  Json c = {{"type", "quadric"}, {"kind", "cylinder"}, {"a", 0.32}, {"b", 0.32}, {"capped", true},
            {"bounds", {{"min", {-0.32, -0.32, -1.5}}, {"max", {0.32, 0.32, 1.5}}}}};
  if (!axisRotation.empty()) c["transform"] = Json::array({{{"rotate", axisRotation}}});
  return c;
}
Json op(const char* name, Json l, Json r) { return {{"type", "csg"}, {"op", name}, {"left", l}, {"right", r}}; }

// Leaves of a csg object, depth first.
void collect(const Json& j, std::vector<Json>& out) {
  if (j["type"] == "csg") {
    collect(j["left"], out);
    collect(j["right"], out);
  } else {
    out.push_back(j);
  }
}

Tree make(std::string name, Json csg) {
  Tree t{std::move(name), std::move(csg), {}};
  collect(t.csg, t.leaves);
  return t;
}

Json chain(int n) {
  Json j = sphere(-1, 0, 0, 0.6);
  for (int i = 1; i < n; ++i) j = op("union", j, sphere(-1 + 2.0 * i / (n - 1), 0.3 * std::sin(i), 0, 0.6));
  return j;
}

Json block(bool cylinders) {
  Json drills = cylinders ? op("union", op("union", cylinder({0, 1, 0, 90}), cylinder({1, 0, 0, 90})), cylinder({}))
                          : op("union", op("union", box({-1.5, -0.32, -0.32}, {1.5, 0.32, 0.32}),
                                                box({-0.32, -1.5, -0.32}, {0.32, 1.5, 0.32})),
                                       box({-0.32, -0.32, -1.5}, {0.32, 0.32, 1.5}));
  Json rounded = op("intersection", box({-1, -1, -1}, {1, 1, 1}), sphere(0, 0, 0, 1.4));
  return op("difference", op("difference", rounded, drills), sphere(1, 1, 1, 0.55));
}

struct Rays {
  std::vector<Ray> rays;
};

// An orthographic grid over the box [lo, hi] from each of three directions.
Rays gridRays(const Vec3d& lo, const Vec3d& hi, int n) {
  Rays r;
  Vec3d c = (lo + hi) * 0.5, e = hi - lo;
  double size = std::max(e.x, std::max(e.y, e.z));
  Vec3d dirs[] = {normalize(Vec3d(-1, -0.8, -0.6)), normalize(Vec3d(0.3, -1, 0.2)), normalize(Vec3d(0.7, 0.2, -1))};
  for (const Vec3d& d : dirs) {
    Vec3d u = normalize(cross(d, std::abs(d.y) < 0.9 ? Vec3d(0, 1, 0) : Vec3d(1, 0, 0))), v = cross(u, d);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        Vec3d o = c - d * (2 * size) + u * (size * ((i + 0.5) / n - 0.5)) + v * (size * ((j + 0.5) / n - 0.5));
        Ray ray;
        ray.origin = Vec3f(o);
        ray.direction = Vec3f(d);
        ray.mask = kCameraRayMask;
        r.rays.push_back(ray);
      }
  }
  return r;
}

double best(int runs, const std::function<void()>& f) {
  double b = 1e30;
  for (int k = 0; k < runs; ++k) {
    auto t0 = Clock::now();
    f();
    b = std::min(b, std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return b;
}

std::unique_ptr<RenderScene> sceneOf(const std::vector<Json>& objects) {
  Json j = {{"lancer", 1}, {"objects", objects}};
  return loadSceneJson(j, "bench", ".");
}

volatile double sink = 0;

}  // namespace

int main(int argc, char** argv) {
  int size = 256, runs = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--size")) size = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--runs")) runs = std::atoi(argv[i + 1]);
  }
  try {
    std::vector<Tree> trees = {make("lens (sphere n sphere)",
                                    op("intersection", sphere(-0.5, 0, 0, 1), sphere(0.5, 0, 0, 1))),
                               make("union chain of 4 spheres", chain(4)),
                               make("union chain of 16 spheres", chain(16)),
                               make("drilled block, square drills", block(false))};
    bool quadrics = true;
    try {
      PluginLoader::global().require(TypeCategory::Shape, "quadric", "csg_cost");
    } catch (const Error&) {
      quadrics = false;
    }
    if (quadrics) trees.push_back(make("drilled block, cylinder drills", block(true)));

    double load = -1;  // the machine's 1-minute load average, printed with the conditions
    if (FILE* f = std::fopen("/proc/loadavg", "r")) {
      if (std::fscanf(f, "%lf", &load) != 1) load = -1;
      std::fclose(f);
    }
    std::printf("csg_cost: %d x %d orthographic rays per view, 3 views, 1 thread, best of %d runs, load average %.2f\n",
                size, size, runs, load);
    std::printf("%-32s %6s %6s %11s %11s %7s %11s %11s %7s %11s\n", "tree", "leaves", "hit%", "csg ns", "leaves ns",
                "ratio", "csg x ns", "leaf x ns", "ratio", "shade ns");
    Json results = Json::array();
    for (const Tree& t : trees) {
      auto csgScene = sceneOf({t.csg});
      auto leafScene = sceneOf(t.leaves);
      const Shape& csgShape = *csgScene->objects[0].shape;
      Vec3d lo, hi;
      csgShape.solid()->solidBounds(lo, hi);
      Rays rays = gridRays(lo, hi, size);
      size_t n = rays.rays.size();

      std::vector<RayHit> hits(n);
      std::vector<char> hit(n);
      double tCsg = best(runs, [&] {
        for (size_t i = 0; i < n; ++i) hit[i] = csgScene->embree->intersect(rays.rays[i], hits[i]);
      });
      double tLeaves = best(runs, [&] {
        RayHit h;
        size_t c = 0;
        for (size_t i = 0; i < n; ++i) c += leafScene->embree->intersect(rays.rays[i], h);
        sink = sink + double(c);
      });
      std::vector<Crossing> buf;
      double tCsgX = best(runs, [&] {
        size_t c = 0;
        for (const Ray& r : rays.rays) {
          buf.clear();
          csgShape.solid()->crossings(Vec3d(r.origin), Vec3d(r.direction), 0, 1e300, buf);
          c += buf.size();
        }
        sink = sink + double(c);
      });
      double tLeafX = best(runs, [&] {
        size_t c = 0;
        for (const Ray& r : rays.rays)
          for (const auto& o : leafScene->objects) {
            buf.clear();
            o.shape->solid()->crossings(Vec3d(r.origin), Vec3d(r.direction), 0, 1e300, buf);
            c += buf.size();
          }
        sink = sink + double(c);
      });
      size_t hitCount = 0;
      for (char h : hit) hitCount += h;
      double tShade = best(runs, [&] {
        double s = 0;
        for (size_t i = 0; i < n; ++i)
          if (hit[i]) s += csgShape.surfaceHit(rays.rays[i], hits[i]).p.x;
        sink = sink + s;
      });
      auto ns = [&](double seconds, size_t count) { return 1e9 * seconds / double(std::max<size_t>(count, 1)); };
      double a = ns(tCsg, n), b = ns(tLeaves, n), c = ns(tCsgX, n), d = ns(tLeafX, n), e = ns(tShade, hitCount);
      std::printf("%-32s %6zu %6.1f %11.1f %11.1f %7.2f %11.1f %11.1f %7.2f %11.1f\n", t.name.c_str(), t.leaves.size(),
                  100.0 * hitCount / n, a, b, a / b, c, d, c / d, e);
      results.push_back({{"tree", t.name}, {"leaves", t.leaves.size()}, {"rays", n}, {"hits", hitCount},
                         {"csg_embree_ns_per_ray", a}, {"leaves_embree_ns_per_ray", b},
                         {"csg_crossings_ns_per_ray", c}, {"leaf_crossings_ns_per_ray", d},
                         {"csg_surface_hit_ns_per_hit", e}});
    }
    std::printf("csg: the csg object through Embree; leaves: the same leaves as separate Embree objects;\n"
                "csg x / leaf x: Solid::crossings of the csg / of every leaf, summed (double, no Embree);\n"
                "shade: Shape::surfaceHit per csg hit (re-classifies the ray).\n");
    Json out = {{"benchmark", "csg_cost"}, {"rays_per_view", size * size}, {"views", 3}, {"threads", 1},
                {"runs", runs}, {"load_average", load}, {"results", results}};
    std::printf("%s\n", out.dump().c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "csg_cost: %s\n", e.what());
    return 1;
  }
  return 0;
}
