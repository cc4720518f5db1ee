// lancer_bench_accel: the accel plugin's structures (bvh, octree, grid) against Embree on
// the same scenes, rays and engine path (Accelerator::intersect / occluded).
//
// Scenes, generated in memory (meshes go through a temporary binary PLY and lancer's own
// scene loader, so every structure sees exactly the engine's triangles):
//   mesh      the foundation benchmark's displaced UV sphere, 2 S (S - 1) triangles
//             (S = 708: 1,001,112 triangles; --small: S = 100)
//   stadium   "teapot in a stadium": a dense displaced sphere (radius 0.5) at the centre
//             of a stadium 200 units across (stands, field), the camera close to the teapot
//   spheres   10,000 core "sphere" user primitives scattered uniformly in a cube
//   banana    the seed's long thin object: a thin curved tube along a tilted arc
//   hair      many thin strands, each a chain of thin triangle strips, on a head
// Kernels, per scene and structure: build time (median of --builds), memory, and rays per
// second (median of --runs) for primary rays (the camera's pixel centres, closest hit and
// any hit) and incoherent rays (uniform origins in the scene's bounds, uniform directions,
// closest and any hit), on --threads threads. A kernel that would take more than a few
// seconds (the grid on the stadium) runs on a subset of the rays, noted in the table.
// Structures: Embree (the engine's default scene flags, and RTC_SCENE_FLAG_ROBUST), the
// bvh with boxes and with slabs at widths 4 and 2, the octree with both traversals, the
// grid; --add LABEL=JSON adds any accelerator configuration. Builds and kernel runs are
// interleaved across the structures so that load changes hit all alike.
// Checks: every structure's closest hits on the primary rays against Embree's: hit/miss
// mismatches and hits on another primitive at another distance (with ACCEL_DEBUG=1 set,
// each such ray is printed with both triangles measured in double).
//
// Prints a table with ratios to Embree, writes a JSON file and a PNG chart (through
// plot.py, if matplotlib is there), and prints the JSON as its last line.
#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/geometry/triangle_mesh.h"
#include "core/loader/scene_loader.h"
#include "core/plugin/build_context.h"
#include "core/plugin/plugin_loader.h"

namespace {

using Clock = std::chrono::steady_clock;
using lancer::Vec3f;
using Json = nlohmann::ordered_json;

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Options {
  int threads = 2, runs = 3, builds = 3;
  bool small = false;
  int resolution = 512;     // primary rays: resolution^2
  int incoherent = 0;       // 0: resolution^2
  double kernelBudget = 4;  // seconds a kernel may take before it runs on a subset
  bool useMin = false;      // --statistic min: the fastest run instead of the median
  std::vector<std::string> scenes, structures;
  std::vector<std::pair<std::string, std::string>> extra;  // --add LABEL=JSON
  std::string json = "accel_benchmark.json", png = "accel_benchmark.png";
};

[[noreturn]] void usage(const char* argv0) {
  std::fprintf(
      stderr,
      "usage: %s [--small] [--threads N (2)] [--runs N (3)] [--builds N (3)] [--resolution N (512)]\n"
      "          [--incoherent N (resolution^2)] [--scenes mesh,stadium,spheres,banana,hair]\n"
      "          [--structures embree,robust,bvh,bvh2,slabs,slabs2,octree,glassner,grid] [--budget SECONDS "
      "(4)]\n"
      "          [--statistic median|min (median)]\n"
      "          [--add LABEL=JSON (another accelerator, e.g. 'bvh leaf "
      "8={\"type\":\"bvh\",\"leaf_size\":8}')]\n"
      "          [--json FILE (accel_benchmark.json)] [--png FILE (accel_benchmark.png; '' for none)]\n",
      argv0);
  std::exit(2);
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= s.size()) {
    size_t comma = s.find(',', start);
    if (comma == std::string::npos) comma = s.size();
    if (comma > start) out.push_back(s.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

Options parseOptions(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(argv[0]);
      return argv[++i];
    };
    auto positive = [&]() {
      int v = std::atoi(value().c_str());
      if (v <= 0) usage(argv[0]);
      return v;
    };
    if (a == "--small")
      o.small = true;
    else if (a == "--threads")
      o.threads = positive();
    else if (a == "--runs")
      o.runs = positive();
    else if (a == "--builds")
      o.builds = positive();
    else if (a == "--resolution")
      o.resolution = positive();
    else if (a == "--incoherent")
      o.incoherent = positive();
    else if (a == "--budget")
      o.kernelBudget = std::atof(value().c_str());
    else if (a == "--statistic") {
      std::string v = value();
      if (v != "min" && v != "median") usage(argv[0]);
      o.useMin = v == "min";
    } else if (a == "--scenes")
      o.scenes = splitList(value());
    else if (a == "--structures")
      o.structures = splitList(value());
    else if (a == "--json")
      o.json = value();
    else if (a == "--add") {
      std::string v = value();
      auto eq = v.find('=');
      if (eq == std::string::npos) usage(argv[0]);
      o.extra.push_back({v.substr(0, eq), v.substr(eq + 1)});
    } else if (a == "--png")
      o.png = value();
    else
      usage(argv[0]);
  }
  if (o.small && o.resolution == 512) o.resolution = 256;
  if (!o.incoherent) o.incoherent = o.resolution * o.resolution;
  if (o.scenes.empty()) o.scenes = {"mesh", "stadium", "spheres", "banana", "hair"};
  if (o.structures.empty())
    o.structures = {"embree", "robust", "bvh", "bvh2", "slabs", "slabs2", "octree", "glassner", "grid"};
  return o;
}

// ---- structures ------------------------------------------------------------------------

struct Structure {
  std::string key, label, json;  // json: the accelerator parameters ("" for Embree)
};

const std::vector<Structure>& allStructures() {
  static const std::vector<Structure> s = {
      {"embree", "embree", ""},
      {"robust", "embree robust", "robust"},
      {"bvh", "bvh aabb 4-wide", R"({"type":"bvh","width":4})"},
      {"bvh2", "bvh aabb 2-wide", R"({"type":"bvh","width":2})"},
      {"slabs", "bvh slabs 4-wide", R"({"type":"bvh","bounding_volume":"slabs","width":4})"},
      {"slabs2", "bvh slabs 2-wide", R"({"type":"bvh","bounding_volume":"slabs","width":2})"},
      {"octree", "octree parametric", R"({"type":"octree","traversal":"parametric"})"},
      {"glassner", "octree glassner", R"({"type":"octree","traversal":"glassner"})"},
      {"grid", "grid (density 4)", R"({"type":"grid"})"},
  };
  return s;
}

// ---- scene generation --------------------------------------------------------------------

struct Mesh {
  std::vector<Vec3f> p;
  std::vector<uint32_t> idx;
  void append(const Mesh& m) {
    uint32_t base = uint32_t(p.size());
    p.insert(p.end(), m.p.begin(), m.p.end());
    for (uint32_t i : m.idx) idx.push_back(base + i);
  }
};

// The foundation benchmark's mesh (benchmarks/primary_rays.cpp), centred at c, scaled by s.
Mesh bumpySphere(int S, Vec3f c = Vec3f(0.f), float s = 1) {
  Mesh m;
  auto radius = [](double theta, double phi) {
    return 1.0 + 0.06 * std::sin(7 * theta) * std::sin(9 * phi) +
           0.03 * std::sin(19 * theta + 1) * std::sin(23 * phi + 2) +
           0.01 * std::sin(61 * theta + 3) * std::sin(57 * phi + 1);
  };
  m.p.push_back(c + Vec3f(0, float(radius(0, 0)), 0) * s);
  for (int i = 1; i < S; ++i) {
    double theta = M_PI * i / S;
    for (int j = 0; j < S; ++j) {
      double phi = 2 * M_PI * j / S, r = radius(theta, phi);
      m.p.push_back(c + Vec3f(float(r * std::sin(theta) * std::cos(phi)), float(r * std::cos(theta)),
                              float(r * std::sin(theta) * std::sin(phi))) *
                            s);
    }
  }
  m.p.push_back(c + Vec3f(0, float(-radius(M_PI, 0)), 0) * s);
  uint32_t south = uint32_t(m.p.size() - 1);
  auto ring = [S](int i, int j) { return uint32_t(1 + (i - 1) * S + (j % S)); };
  auto tri = [&](uint32_t a, uint32_t b, uint32_t cc) {
    const Vec3f &pa = m.p[a], &pb = m.p[b], &pc = m.p[cc];
    if (lancer::dot(lancer::cross(pb - pa, pc - pa), pa + pb + pc - c * 3.f) < 0) std::swap(b, cc);
    m.idx.insert(m.idx.end(), {a, b, cc});
  };
  for (int j = 0; j < S; ++j) tri(0, ring(1, j), ring(1, j + 1));
  for (int i = 1; i + 1 < S; ++i)
    for (int j = 0; j < S; ++j) {
      tri(ring(i, j), ring(i + 1, j), ring(i + 1, j + 1));
      tri(ring(i, j), ring(i + 1, j + 1), ring(i, j + 1));
    }
  for (int j = 0; j < S; ++j) tri(south, ring(S - 1, j + 1), ring(S - 1, j));
  return m;
}

// A tube of `sides` around the polyline `path` (closed rings, open ends).
Mesh tube(const std::vector<Vec3f>& path, float radius, int sides) {
  Mesh m;
  size_t n = path.size();
  for (size_t i = 0; i < n; ++i) {
    Vec3f t = lancer::normalize(path[std::min(i + 1, n - 1)] - path[i > 0 ? i - 1 : 0]), u, v;
    lancer::orthonormalBasis(t, u, v);
    for (int k = 0; k < sides; ++k) {
      double a = 2 * M_PI * k / sides;
      m.p.push_back(path[i] + (u * float(std::cos(a)) + v * float(std::sin(a))) * radius);
    }
  }
  for (size_t i = 0; i + 1 < n; ++i)
    for (int k = 0; k < sides; ++k) {
      uint32_t a = uint32_t(i * sides + k), b = uint32_t(i * sides + (k + 1) % sides), c = a + sides,
               d = b + sides;
      m.idx.insert(m.idx.end(), {a, b, d, a, d, c});
    }
  return m;
}

void writeBinaryPly(const std::string& path, const Mesh& m) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw lancer::Error(path + ": cannot write");
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << m.p.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << m.idx.size() / 3
      << "\nproperty list uchar uint vertex_indices\nend_header\n";
  out.write(reinterpret_cast<const char*>(m.p.data()), std::streamsize(m.p.size() * sizeof(Vec3f)));
  std::vector<char> faces(m.idx.size() / 3 * 13);
  for (size_t t = 0; t < m.idx.size() / 3; ++t) {
    faces[13 * t] = 3;
    std::memcpy(&faces[13 * t + 1], &m.idx[3 * t], 12);
  }
  out.write(faces.data(), std::streamsize(faces.size()));
  if (!out) throw lancer::Error(path + ": write failed");
}

struct BenchScene {
  std::string name, description;
  std::unique_ptr<lancer::RenderScene> scene;
  size_t primitives = 0;
};

Json camera(Vec3f pos, Vec3f at, double fov) {
  return {{"type", "perspective"},
          {"position", {pos.x, pos.y, pos.z}},
          {"look_at", {at.x, at.y, at.z}},
          {"up", {0, 1, 0}},
          {"fov", fov}};
}

BenchScene makeScene(const std::string& name, const Options& opt) {
  std::mt19937_64 rng(2024);
  auto U = [&](double a, double b) {
    return a + (b - a) * std::uniform_real_distribution<double>(0, 1)(rng);
  };
  std::vector<Mesh> meshes;
  Json objects = Json::array(), cam;
  std::string description;
  if (name == "mesh") {
    int S = opt.small ? 100 : 708;
    meshes.push_back(bumpySphere(S));
    cam = camera({0, 0.4f, 3.2f}, {0, 0, 0}, 40);
    description = "displaced sphere";
  } else if (name == "stadium") {
    int S = opt.small ? 60 : 160;
    meshes.push_back(bumpySphere(S, {0, 0.5f, 0}, 0.5f));  // the teapot
    Mesh stadium;
    // The field: 200 x 200, two triangles.
    stadium.p = {{-100, 0, -100}, {100, 0, -100}, {100, 0, 100}, {-100, 0, 100}};
    stadium.idx = {0, 2, 1, 0, 3, 2};
    // The stands: a ring of sloped quads from radius 80 to 100, 20 rows high.
    const int around = 96, rows = 6;
    for (int k = 0; k < around; ++k)
      for (int r = 0; r < rows; ++r) {
        double a0 = 2 * M_PI * k / around, a1 = 2 * M_PI * (k + 1) / around;
        float r0 = 80 + 20.f * r / rows, r1 = 80 + 20.f * (r + 1) / rows, y0 = 30.f * r / rows,
              y1 = 30.f * (r + 1) / rows;
        uint32_t b = uint32_t(stadium.p.size());
        stadium.p.insert(stadium.p.end(), {{float(r0 * std::cos(a0)), y0, float(r0 * std::sin(a0))},
                                           {float(r0 * std::cos(a1)), y0, float(r0 * std::sin(a1))},
                                           {float(r1 * std::cos(a1)), y1, float(r1 * std::sin(a1))},
                                           {float(r1 * std::cos(a0)), y1, float(r1 * std::sin(a0))}});
        stadium.idx.insert(stadium.idx.end(), {b, b + 1, b + 2, b, b + 2, b + 3});
      }
    meshes.push_back(stadium);
    cam = camera({1.2f, 1.1f, 2.6f}, {0, 0.5f, 0}, 40);
    description = "dense sphere of radius 0.5 in a 200-unit stadium";
  } else if (name == "spheres") {
    int n = opt.small ? 1000 : 10000;
    for (int k = 0; k < n; ++k)
      objects.push_back(
          {{"type", "sphere"}, {"center", {U(-10, 10), U(-10, 10), U(-10, 10)}}, {"radius", U(0.1, 0.3)}});
    cam = camera({0, 0, 28}, {0, 0, 0}, 45);
    description = std::to_string(n) + " spheres in a cube of side 20";
  } else if (name == "banana") {
    int segments = opt.small ? 400 : 4000, sides = opt.small ? 8 : 16;
    std::vector<Vec3f> path;
    Vec3f axisU = lancer::normalize(Vec3f(1, 0.4f, 0.2f)),
          axisV = lancer::normalize(lancer::cross(axisU, Vec3f(0.3f, 0.2f, 1)));
    for (int i = 0; i <= segments; ++i) {
      double a = -M_PI / 3 + 2 * M_PI / 3 * i / segments;  // a 120-degree arc of radius 5
      path.push_back((axisU * float(std::sin(a)) + axisV * float(1 - std::cos(a))) * 5.f);
    }
    meshes.push_back(tube(path, 0.05f, sides));
    cam = camera({0, 1.5f, 12}, {0, 1, 0}, 50);
    description = "tube of radius 0.05 along a 120-degree arc of radius 5";
  } else if (name == "hair") {
    int strands = opt.small ? 2000 : 20000, segments = 8;
    Mesh hair;
    for (int s = 0; s < strands; ++s) {
      // A root on the upper half of a unit sphere, growing out and curling down.
      double z = U(0, 1), phi = U(0, 2 * M_PI), rr = std::sqrt(1 - z * z);
      Vec3f n(float(rr * std::cos(phi)), float(z), float(rr * std::sin(phi)));
      Vec3f p = n, dir = n, side = lancer::normalize(lancer::cross(n, Vec3f(0, 1, 0.01f)));
      float len = float(U(0.6, 1.2)) / segments, width = 0.002f;
      uint32_t base = uint32_t(hair.p.size());
      for (int k = 0; k <= segments; ++k) {
        hair.p.push_back(p - side * width);
        hair.p.push_back(p + side * width);
        dir = lancer::normalize(dir + Vec3f(0, -0.25f, 0) + lancer::cross(dir, side) * 0.1f);
        p = p + dir * len;
      }
      for (int k = 0; k < segments; ++k) {
        uint32_t a = base + 2 * k;
        hair.idx.insert(hair.idx.end(), {a, a + 1, a + 3, a, a + 3, a + 2});
      }
    }
    meshes.push_back(hair);
    objects.push_back({{"type", "sphere"}, {"center", {0, 0, 0}}, {"radius", 0.98}});
    cam = camera({0, 0.5f, 4.5f}, {0, 0, 0}, 45);
    description = std::to_string(strands) + " strands of 8 thin strips on a head";
  } else {
    throw lancer::Error("unknown scene '" + name + "'");
  }
  std::vector<std::string> files;
  for (size_t i = 0; i < meshes.size(); ++i) {
    files.push_back("/tmp/lancer_bench_accel_" + std::to_string(getpid()) + "_" + name + std::to_string(i) +
                    ".ply");
    writeBinaryPly(files.back(), meshes[i]);
    objects.push_back({{"type", "mesh"}, {"file", files.back()}});
  }
  Json json = {{"film", {{"width", opt.resolution}, {"height", opt.resolution}, {"spp", 1}}},
               {"camera", cam},
               {"objects", objects}};
  BenchScene b;
  b.name = name;
  try {
    b.scene = lancer::loadSceneJson(json, "<accel benchmark " + name + ">", "/tmp");
  } catch (...) {
    for (auto& f : files) std::filesystem::remove(f);
    throw;
  }
  for (auto& f : files) std::filesystem::remove(f);
  for (const Mesh& m : meshes) b.primitives += m.idx.size() / 3;
  b.primitives += objects.size() - meshes.size();
  b.description = description;
  return b;
}

// ---- rays and kernels --------------------------------------------------------------------

struct Rays {
  std::vector<lancer::Ray> primary, incoherent;
};

Rays makeRays(const lancer::Scene& scene, const Options& opt) {
  Rays r;
  int n = opt.resolution;
  r.primary.resize(size_t(n) * n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      r.primary[size_t(y) * n + x] = scene.camera->generateRay({x + 0.5f, y + 0.5f}, {0.5f, 0.5f});
  // Incoherent: uniform in the bounds of every object's Embree bounds.
  RTCBounds b;
  rtcGetSceneBounds(scene.embree->handle(), &b);
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<float> u(0, 1);
  r.incoherent.resize(opt.incoherent);
  for (lancer::Ray& ray : r.incoherent) {
    ray.origin = {b.lower_x + (b.upper_x - b.lower_x) * u(rng), b.lower_y + (b.upper_y - b.lower_y) * u(rng),
                  b.lower_z + (b.upper_z - b.lower_z) * u(rng)};
    float z = 1 - 2 * u(rng), phi = 2 * float(M_PI) * u(rng), s = std::sqrt(std::max(0.f, 1 - z * z));
    ray.direction = {s * std::cos(phi), s * std::sin(phi), z};
    ray.mask = lancer::kSecondaryRayMask;
  }
  return r;
}

struct HitId {
  uint32_t geomId, primId;
  float t;
};

// Runs a kernel over rays[0, count) on the arena; returns seconds.
template <typename Fn>
double timed(tbb::task_arena& arena, size_t count, Fn&& fn) {
  auto start = Clock::now();
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 256), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) fn(i);
    });
  });
  return secondsSince(start);
}

struct KernelResult {
  double mraysPerSecond = 0;
  size_t rays = 0;  // rays actually traced per run (a subset when over budget)
  size_t hits = 0;
};

// Traces rays[0, count) once; returns seconds (and the hit count).
double runKernel(tbb::task_arena& arena, const lancer::Accelerator& a, const std::vector<lancer::Ray>& rays,
                 size_t count, bool any, size_t* hits = nullptr) {
  std::atomic<size_t> h{0};
  double s = timed(arena, count, [&](size_t i) {
    bool hit;
    if (any) {
      hit = a.occluded(rays[i]);
    } else {
      lancer::RayHit rh;
      hit = a.intersect(rays[i], rh);
    }
    if (hit) h.fetch_add(1, std::memory_order_relaxed);
  });
  if (hits) *hits = h.load();
  return s;
}

// How many of the rays fit the time budget of a kernel (all of them, unless the
// structure is very slow on this scene): measured on a sample.
size_t raysWithinBudget(tbb::task_arena& arena, const lancer::Accelerator& a,
                        const std::vector<lancer::Ray>& rays, bool any, const Options& opt) {
  size_t count = rays.size(), sample = std::max<size_t>(1024, count / 64);
  if (sample >= count) return count;
  double s = runKernel(arena, a, rays, sample, any);
  double projected = s * double(count) / double(sample) * (opt.runs + 1);
  if (projected > opt.kernelBudget)
    count = std::max(sample, size_t(double(count) * opt.kernelBudget / projected));
  return count;
}

void debugMismatch(const lancer::Scene& scene, const lancer::Ray& ray, const HitId& e, const HitId& m) {
  auto info = [&](const HitId& h) {
    const lancer::TriangleMesh* mesh = scene.objects[h.geomId].shape->triangleMesh();
    if (!mesh) return std::string("user");
    const uint32_t* t = mesh->triangle(h.primId);
    lancer::Vec3d p[3] = {lancer::Vec3d(mesh->position(t[0])), lancer::Vec3d(mesh->position(t[1])),
                          lancer::Vec3d(mesh->position(t[2]))};
    lancer::Vec3d o(ray.origin), d(ray.direction), n = lancer::cross(p[1] - p[0], p[2] - p[0]);
    double tt = lancer::dot(n, p[0] - o) / lancer::dot(n, d);
    lancer::Vec3d P = o + d * tt;
    double inside = 1e30;
    for (int k = 0; k < 3; ++k) {
      lancer::Vec3d a = p[k], b = p[(k + 1) % 3];
      inside = std::min(
          inside, lancer::dot(lancer::cross(b - a, P - a), n) / (lancer::length(n) * lancer::length(b - a)));
    }
    char buf[400];
    std::snprintf(
        buf, sizeof buf,
        "%u/%u t %.9g (double %.9g) inside %.3g area %.3g [%.9g %.9g %.9g | %.9g %.9g %.9g | %.9g %.9g %.9g]",
        h.geomId, h.primId, h.t, tt, inside, lancer::length(n) / 2, p[0].x, p[0].y, p[0].z, p[1].x, p[1].y,
        p[1].z, p[2].x, p[2].y, p[2].z);
    return std::string(buf);
  };
  std::printf("  mismatch: o (%.9g %.9g %.9g) d (%.9g %.9g %.9g): embree %s; ours %s\n", ray.origin.x,
              ray.origin.y, ray.origin.z, ray.direction.x, ray.direction.y, ray.direction.z, info(e).c_str(),
              info(m).c_str());
}

// ---- Embree as one of the structures -----------------------------------------------------

std::atomic<int64_t> gEmbreeBytes{0};
bool embreeMemory(void*, ssize_t bytes, bool) {
  gEmbreeBytes += bytes;
  return true;
}

std::unique_ptr<lancer::EmbreeScene> buildEmbree(lancer::Scene& scene, bool robust, double& seconds,
                                                 int64_t& bytes) {
  auto e = std::make_unique<lancer::EmbreeScene>(robust);
  gEmbreeBytes = 0;
  rtcSetDeviceMemoryMonitorFunction(e->device(), embreeMemory, nullptr);
  auto start = Clock::now();
  for (lancer::SceneObject& o : scene.objects) {
    uint32_t mask = lancer::kSecondaryRayMask | (o.visibleToCamera ? lancer::kCameraRayMask : 0u) |
                    (o.castsShadows ? lancer::kShadowRayMask : 0u);
    o.shape->attach(*e, mask);
  }
  e->commit();
  seconds = secondsSince(start);
  bytes = gEmbreeBytes.load();
  return e;
}

std::unique_ptr<lancer::Accelerator> createAccelerator(const std::string& json) {
  static lancer::BuildContext context("<accel benchmark>", "/tmp");
  Json j = Json::parse(json);
  return context.create<lancer::Accelerator>(lancer::TypeCategory::Accelerator,
                                             lancer::Params(j, "<benchmark>", "accelerator"));
}

size_t bytesOf(const std::string& describe) {
  auto pos = describe.rfind(" bytes");
  if (pos == std::string::npos) return 0;
  size_t start = describe.rfind(' ', pos - 1);
  return std::strtoull(describe.c_str() + start + 1, nullptr, 10);
}

}  // namespace

int main(int argc, char** argv) try {
  Options opt = parseOptions(argc, argv);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, opt.threads);
  tbb::task_arena arena(opt.threads);
  std::vector<Structure> structures;
  for (const std::string& k : opt.structures) {
    auto it = std::find_if(allStructures().begin(), allStructures().end(),
                           [&](const Structure& s) { return s.key == k; });
    if (it == allStructures().end()) throw lancer::Error("unknown structure '" + k + "'");
    structures.push_back(*it);
  }
  for (auto& [label, json] : opt.extra) structures.push_back({label, label, json});
  if (structures.empty() || structures[0].key != "embree")
    throw lancer::Error("--structures must start with embree (the ratios are to it)");

  Json out = {{"benchmark", "accel"},
              {"threads", opt.threads},
              {"runs", opt.runs},
              {"builds", opt.builds},
              {"small", opt.small},
              {"primary_rays", opt.resolution * opt.resolution},
              {"incoherent_rays", opt.incoherent},
              {"scenes", Json::array()}};
  std::printf(
      "accel benchmark: %d threads, median of %d runs (builds: %d), primary %dx%d rays, %d incoherent "
      "rays%s\n",
      opt.threads, opt.runs, opt.builds, opt.resolution, opt.resolution, opt.incoherent,
      opt.small ? " (--small)" : "");

  for (const std::string& sceneName : opt.scenes) {
    auto t0 = Clock::now();
    BenchScene bs = makeScene(sceneName, opt);
    Rays rays = makeRays(*bs.scene, opt);
    std::printf("\n== %s: %s, %zu primitives (generated and loaded in %.1f s)\n", bs.name.c_str(),
                bs.description.c_str(), bs.primitives, secondsSince(t0));
    std::printf("%-20s %9s %8s %10s %8s | %9s %8s %9s %8s | %9s %8s %9s %8s | %s\n", "structure", "build s",
                "x emb", "MB", "x emb", "prim hit", "x emb", "prim any", "x emb", "inc hit", "x emb",
                "inc any", "x emb", "check");
    Json sceneJson = {{"name", bs.name},
                      {"description", bs.description},
                      {"primitives", bs.primitives},
                      {"structures", Json::array()}};
    std::vector<HitId> embreeIds(rays.primary.size()), ids(rays.primary.size());
    double eBuild = 0, eBytes = 0, eRate[4] = {0, 0, 0, 0};
    // Builds, kernels and runs are interleaved across the structures (build 1 of each,
    // build 2 of each, ...; run 1 of each kernel on each structure, run 2, ...), so that
    // a change in the machine's load during the benchmark hits every structure alike.
    struct Built {
      std::unique_ptr<lancer::Accelerator> accel;
      std::unique_ptr<lancer::EmbreeScene> embree;
      std::vector<double> buildTimes;
      double bytes = 0;
      std::string describe;
      const lancer::Accelerator& get() const {
        return embree ? static_cast<const lancer::Accelerator&>(*embree) : *accel;
      }
    };
    std::vector<Built> built(structures.size());
    for (int b = 0; b < opt.builds; ++b)
      for (size_t si = 0; si < structures.size(); ++si) {
        const Structure& st = structures[si];
        Built& x = built[si];
        x.accel.reset();
        x.embree.reset();
        if (st.json.empty() || st.json == "robust") {
          double sec;
          int64_t by;
          arena.execute([&] { x.embree = buildEmbree(*bs.scene, st.json == "robust", sec, by); });
          x.buildTimes.push_back(sec);
          x.bytes = double(by);
          x.describe = x.embree->describe();
        } else {
          auto acc = createAccelerator(st.json);
          auto start = Clock::now();
          arena.execute([&] { acc->build(*bs.scene); });
          x.buildTimes.push_back(secondsSince(start));
          x.accel = std::move(acc);
          x.describe = x.accel->describe();
          x.bytes = double(bytesOf(x.describe));
        }
      }
    // The check: closest hits of every primary ray against Embree's (untimed).
    std::vector<std::array<size_t, 3>> checks(structures.size(), {0, 0, 0});
    for (size_t si = 0; si < structures.size(); ++si) {
      std::vector<HitId>& myIds = si == 0 ? embreeIds : ids;
      const lancer::Accelerator& a = built[si].get();
      timed(arena, rays.primary.size(), [&](size_t i) {
        lancer::RayHit rh;
        bool hit = a.intersect(rays.primary[i], rh);
        myIds[i] = hit ? HitId{rh.geomId, rh.primId, rh.t} : HitId{~0u, ~0u, 0};
      });
      if (si == 0) continue;
      // Where the two disagree: a hit against a miss, or another primitive at another
      // distance (ours nearer: Embree went through a crack; Embree nearer: we did).
      for (size_t i = 0; i < ids.size(); ++i) {
        bool h0 = embreeIds[i].geomId != ~0u, h1 = ids[i].geomId != ~0u;
        if (h0 != h1)
          ++checks[si][0];
        else if (h0 && (embreeIds[i].geomId != ids[i].geomId || embreeIds[i].primId != ids[i].primId) &&
                 std::abs(embreeIds[i].t - ids[i].t) > 1e-4f * std::max(1.f, embreeIds[i].t)) {
          ++checks[si][1];
          checks[si][2] += ids[i].t < embreeIds[i].t;
          if (std::getenv("ACCEL_DEBUG")) debugMismatch(*bs.scene, rays.primary[i], embreeIds[i], ids[i]);
        }
      }
    }
    // The kernels.
    const char* names[4] = {"primary_closest", "primary_any", "incoherent_closest", "incoherent_any"};
    std::vector<std::array<KernelResult, 4>> results(structures.size());
    for (int k = 0; k < 4; ++k) {
      const std::vector<lancer::Ray>& rs = k < 2 ? rays.primary : rays.incoherent;
      bool any = k % 2;
      std::vector<size_t> counts(structures.size());
      std::vector<std::vector<double>> times(structures.size());
      for (size_t si = 0; si < structures.size(); ++si) {
        counts[si] = raysWithinBudget(arena, built[si].get(), rs, any, opt);
        runKernel(arena, built[si].get(), rs, counts[si], any);  // warm-up
      }
      for (int r = 0; r < opt.runs; ++r)
        for (size_t si = 0; si < structures.size(); ++si) {
          size_t hits = 0;
          times[si].push_back(runKernel(arena, built[si].get(), rs, counts[si], any, &hits));
          results[si][k].hits = hits;
        }
      for (size_t si = 0; si < structures.size(); ++si) {
        results[si][k].rays = counts[si];
        double s = opt.useMin ? *std::min_element(times[si].begin(), times[si].end()) : median(times[si]);
        results[si][k].mraysPerSecond = double(counts[si]) / s / 1e6;
      }
    }
    for (size_t si = 0; si < structures.size(); ++si) {
      const Structure& st = structures[si];
      const Built& x = built[si];
      const KernelResult* kr = results[si].data();
      double build = median(x.buildTimes);
      if (si == 0) {
        eBuild = build;
        eBytes = x.bytes;
        for (int i = 0; i < 4; ++i) eRate[i] = kr[i].mraysPerSecond;
      }
      auto ratio = [](double a, double b) { return b > 0 ? a / b : 0.0; };
      std::string check = si == 0 ? "reference"
                                  : std::to_string(checks[si][0]) + " hit/miss, " +
                                        std::to_string(checks[si][1]) + " other prim (" +
                                        std::to_string(checks[si][2]) + " ours nearer)";
      bool subset = false;
      for (int i = 0; i < 4; ++i)
        subset |= kr[i].rays < (i < 2 ? rays.primary.size() : rays.incoherent.size());
      std::printf(
          "%-20s %9.3f %8.2f %10.1f %8.2f | %9.3f %8.2f %9.3f %8.2f | %9.3f %8.2f %9.3f %8.2f | %s%s\n",
          st.label.c_str(), build, ratio(build, eBuild), x.bytes / 1e6, ratio(x.bytes, eBytes),
          kr[0].mraysPerSecond, ratio(kr[0].mraysPerSecond, eRate[0]), kr[1].mraysPerSecond,
          ratio(kr[1].mraysPerSecond, eRate[1]), kr[2].mraysPerSecond, ratio(kr[2].mraysPerSecond, eRate[2]),
          kr[3].mraysPerSecond, ratio(kr[3].mraysPerSecond, eRate[3]), check.c_str(),
          subset ? " (a subset of the rays: over budget)" : "");
      Json sj = {{"key", st.key},
                 {"label", st.label},
                 {"describe", x.describe},
                 {"build_s", build},
                 {"bytes", x.bytes},
                 {"build_vs_embree", ratio(build, eBuild)},
                 {"bytes_vs_embree", ratio(x.bytes, eBytes)}};
      for (int i = 0; i < 4; ++i)
        sj[names[i]] = {{"mrays_per_s", kr[i].mraysPerSecond},
                        {"vs_embree", ratio(kr[i].mraysPerSecond, eRate[i])},
                        {"rays", kr[i].rays},
                        {"hits", kr[i].hits}};
      if (si)
        sj["check"] = {{"hit_miss_mismatches", checks[si][0]},
                       {"other_primitive", checks[si][1]},
                       {"other_primitive_ours_nearer", checks[si][2]}};
      sceneJson["structures"].push_back(sj);
    }
    std::fflush(stdout);
    out["scenes"].push_back(sceneJson);
  }
  {
    std::ofstream f(opt.json);
    f << out.dump(1) << "\n";
  }
  if (!opt.png.empty()) {
    std::string python = std::filesystem::exists(LANCER_SOURCE_DIR "/.venv/bin/python") ? LANCER_SOURCE_DIR
                             "/.venv/bin/python"
                                                                                        : "python3";
    std::string cmd =
        python + " " LANCER_SOURCE_DIR "/benchmarks/accel/plot.py '" + opt.json + "' '" + opt.png + "'";
    int rc = std::system(cmd.c_str());
    std::printf("\nchart: %s%s\n", opt.png.c_str(),
                rc == 0 ? "" : " (plot.py failed: is matplotlib installed?)");
  }
  std::printf("%s\n", out.dump().c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "lancer_bench_accel: %s\n", e.what());
  return 1;
}
