// primary_rays: how close the engine's camera-ray path comes to bare Embree.
//
// One run, four timed kernels (seven with --breakdown) over the same ~1M-triangle mesh,
// the same RTCScene and the same camera rays (1024x1024, 1 spp, box-filter jitter), each on N threads in the
// renderer's own tiling (16x16 tiles, tbb::parallel_for grain 1 inside a task_arena of
// N threads under a global_control of N):
//
//   engine      lancer::render() with the "aov" integrator (camera rays and first-hit
//               data: albedo, normal, depth), timed by the renderer itself
//               (RenderResult::seconds: the tile loop, not the film allocation).
//   bare        per pixel: the same SampleStream draws, the same Camera::generateRay,
//               then rtcIntersect1 on scene.embree->handle(); geomID, primID and t are
//               stored per pixel. This is the fair baseline: it makes the same rays.
//   bare16      the same rays in the renderer's 4x4-pixel blocks, one rtcIntersect16 a
//               block with the coherent-rays hint (what packets give bare Embree; the
//               engine traces camera rays the same way).
//   precomputed rtcIntersect1 alone over the same rays, generated into an array before
//               timing (a ceiling for one ray at a time: Embree's traversal and nothing else).
//   --breakdown adds the engine's per-ray path rebuilt stage by stage on top of "bare"
//   (+ Scene::accelerator->intersect, i.e. the EmbreeScene wrapper through the Accelerator
//   interface, + Shape::surfaceHit, + the rest of Integrator::trace) and
//   prints what each stage adds, in thread-nanoseconds per ray.
//
// Each kernel runs once as a warm-up, then --runs rounds (default 5), every round running
// each kernel once, interleaved; median, min and max are reported. 1 spp is fixed.
//
// The mesh is generated in memory (a displaced UV sphere), written as a binary PLY to
// /tmp and loaded through lancer's own scene path (loadSceneJson with a mesh "file"),
// so the engine runs exactly as it does for a scene file. The PLY is removed after the
// load. Checks: the engine's hit mask (alpha) and depth against bare Embree's, and, in a
// separate untimed render with an integrator that writes the engine's own hit ids, the
// geomID/primID of every pixel.
//
// Prints a table and, as its last line, one JSON object.
#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/film/film.h"
#include "core/integrators/integrator.h"
#include "core/loader/scene_loader.h"
#include "core/render/renderer.h"
#include "core/sampling/sample_stream.h"

// Under `valgrind --tool=callgrind --instr-atstart=no` only the timed kernels are
// instrumented (scene generation, the BVH build and the warm-ups run uninstrumented).
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

namespace {

using Clock = std::chrono::steady_clock;
using lancer::Vec2f;
using lancer::Vec3f;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

struct Options {
  int threads = 2;
  int runs = 5;
  int width = 1024, height = 1024;
  int segments = 708;      // 2 * 708 * 707 = 1,001,112 triangles
  std::string only;        // "" (all), "engine", "bare", "bare16", "precomputed": for profiling one kernel
  bool breakdown = false;  // also time the engine's path stage by stage
  std::string sampler;     // film.sampler ("": the default)
};

[[noreturn]] void usage(const char* argv0) {
  std::fprintf(
      stderr,
      "usage: %s [--threads N (2)] [--runs N (5)] [--resolution N (1024)] [--segments N (708)]\n"
      "          [--only engine|bare|bare16|precomputed] [--breakdown] [--sampler NAME (the default)]\n",
      argv0);
  std::exit(2);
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
    if (a == "--threads")
      o.threads = positive();
    else if (a == "--runs")
      o.runs = positive();
    else if (a == "--resolution")
      o.width = o.height = positive();
    else if (a == "--segments")
      o.segments = std::max(3, positive());
    else if (a == "--only")
      o.only = value();
    else if (a == "--breakdown")
      o.breakdown = true;
    else if (a == "--sampler")
      o.sampler = value();
    else
      usage(argv[0]);
  }
  if (!o.only.empty() && o.only != "engine" && o.only != "bare" && o.only != "bare16" &&
      o.only != "precomputed")
    usage(argv[0]);
  if (o.breakdown && !o.only.empty()) usage(argv[0]);
  return o;
}

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return in ? one + " " + five + " " + fifteen : "?";
}

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      auto colon = line.find(':');
      return colon == std::string::npos ? line : line.substr(colon + 2);
    }
  return "unknown CPU";
}

// ---- the mesh --------------------------------------------------------------------

// A UV sphere of radius ~1 with S segments in longitude and latitude (S-1 rings plus two
// poles, fans at the poles): 2 S (S-1) triangles, S (S-1) + 2 vertices. The radius is
// displaced by a few sine bumps so that the surface is neither flat nor regular.
struct Mesh {
  std::vector<Vec3f> positions;
  std::vector<uint32_t> indices;
};

Mesh bumpySphere(int S) {
  Mesh m;
  auto radius = [](double theta, double phi) {
    return 1.0 + 0.06 * std::sin(7 * theta) * std::sin(9 * phi) +
           0.03 * std::sin(19 * theta + 1) * std::sin(23 * phi + 2) +
           0.01 * std::sin(61 * theta + 3) * std::sin(57 * phi + 1);
  };
  m.positions.push_back({0, float(radius(0, 0)), 0});  // north pole
  for (int i = 1; i < S; ++i) {
    double theta = M_PI * i / S;
    for (int j = 0; j < S; ++j) {
      double phi = 2 * M_PI * j / S, r = radius(theta, phi);
      m.positions.push_back({float(r * std::sin(theta) * std::cos(phi)), float(r * std::cos(theta)),
                             float(r * std::sin(theta) * std::sin(phi))});
    }
  }
  m.positions.push_back({0, float(-radius(M_PI, 0)), 0});  // south pole
  uint32_t south = uint32_t(m.positions.size() - 1);
  auto ring = [S](int i, int j) { return uint32_t(1 + (i - 1) * S + (j % S)); };
  auto tri = [&](uint32_t a, uint32_t b, uint32_t c) {
    // Outward winding (right-hand rule), whatever the parameterisation's orientation.
    const Vec3f &pa = m.positions[a], &pb = m.positions[b], &pc = m.positions[c];
    if (lancer::dot(lancer::cross(pb - pa, pc - pa), pa + pb + pc) < 0) std::swap(b, c);
    m.indices.insert(m.indices.end(), {a, b, c});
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

void writeBinaryPly(const std::string& path, const Mesh& m) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw lancer::Error(path + ": cannot write");
  out << "ply\nformat binary_little_endian 1.0\ncomment lancer primary_rays benchmark mesh\n"
      << "element vertex " << m.positions.size() << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "element face " << m.indices.size() / 3 << "\nproperty list uchar uint vertex_indices\nend_header\n";
  out.write(reinterpret_cast<const char*>(m.positions.data()),
            std::streamsize(m.positions.size() * sizeof(Vec3f)));
  std::vector<char> faces(m.indices.size() / 3 * 13);
  for (size_t t = 0; t < m.indices.size() / 3; ++t) {
    faces[13 * t] = 3;
    std::memcpy(&faces[13 * t + 1], &m.indices[3 * t], 12);  // x86-64: little-endian already
  }
  out.write(faces.data(), std::streamsize(faces.size()));
  if (!out) throw lancer::Error(path + ": write failed");
}

// ---- the verification integrator --------------------------------------------------

// Like "aov" but writes the engine's own hit record: radiance = (geomId, primId, t),
// exact in float for ids below 2^24. Used once, untimed, to compare hit ids per pixel.
class HitIdIntegrator final : public lancer::Integrator {
 public:
  bool usesLighting() const override { return false; }
  lancer::CameraSample trace(const lancer::Scene& scene, const lancer::CameraRay& camera,
                             lancer::SampleStream&, lancer::RayCounters& counters) const override {
    const lancer::Ray& ray = camera.ray;
    lancer::CameraSample out;
    ++counters.camera;
    lancer::RayHit rh;
    if (!lancer::isValidRay(ray) || !scene.accelerator->intersect(ray, rh)) return out;
    out.alpha = 1;
    out.radiance = lancer::Color(float(rh.geomId), float(rh.primId), rh.t);
    return out;
  }
};

// ---- the bare Embree kernels ------------------------------------------------------

struct BareHit {
  uint32_t geomId, primId;
  float t;
};

// The renderer's tiling: 16x16 tiles, one tile per task, in a task_arena of `threads`
// under a global_control of `threads` (both created inside the timed region, as in
// render()); tiled()'s `pixel(x, y, context, counters)` does one pixel; `counters` is per
// task, as the renderer's per-thread RayCounters are.
template <typename TileFn>
double eachTile(const lancer::FilmSettings& fs, int threads, bool coherent, TileFn&& tileFn) {
  constexpr int kTile = 16;
  int tilesX = (fs.width + kTile - 1) / kTile, tilesY = (fs.height + kTile - 1) / kTile;
  auto start = Clock::now();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, tilesX * tilesY, 1),
                      [&](const tbb::blocked_range<int>& range) {
                        RTCIntersectContext context;
                        rtcInitIntersectContext(&context);
                        if (coherent) context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
                        lancer::RayCounters counters;
                        for (int tile = range.begin(); tile != range.end(); ++tile) {
                          int tx = (tile % tilesX) * kTile, ty = (tile / tilesX) * kTile;
                          tileFn(tx, ty, std::min(tx + kTile, fs.width), std::min(ty + kTile, fs.height),
                                 context, counters);
                        }
                      });
  });
  return secondsSince(start);
}

template <typename PixelFn>
double tiled(const lancer::FilmSettings& fs, int threads, PixelFn&& pixel) {
  return eachTile(
      fs, threads, false,
      [&](int tx, int ty, int txEnd, int tyEnd, RTCIntersectContext& context, lancer::RayCounters& counters) {
        for (int y = ty; y < tyEnd; ++y)
          for (int x = tx; x < txEnd; ++x) pixel(x, y, context, counters);
      });
}

// The same tiling, by blocks of 4 x 4 pixels inside each tile (the renderer's packets), with
// the coherent-rays hint: `block(bx, by, bxEnd, byEnd, context)` does one block.
template <typename BlockFn>
double tiledBlocks(const lancer::FilmSettings& fs, int threads, BlockFn&& block) {
  constexpr int kBlock = 4;
  return eachTile(
      fs, threads, true,
      [&](int tx, int ty, int txEnd, int tyEnd, RTCIntersectContext& context, lancer::RayCounters&) {
        for (int by = ty; by < tyEnd; by += kBlock)
          for (int bx = tx; bx < txEnd; bx += kBlock)
            block(bx, by, std::min(bx + kBlock, txEnd), std::min(by + kBlock, tyEnd), context);
      });
}

// Exactly the renderer's ray for sample 0 of pixel (x, y); `samples` is left where the
// renderer leaves it before calling the integrator.
inline lancer::Ray cameraRay(const lancer::Scene& scene, int x, int y, lancer::SampleStream& samples) {
  const lancer::FilmSettings& fs = scene.film;
  Vec2f offset = fs.jitter ? lancer::sampleFilter(fs.filter, samples) : Vec2f(0, 0);
  Vec2f lens = samples.next2D();
  return scene.camera->generateRay({x + 0.5f + offset.x, y + 0.5f + offset.y}, lens);
}
// The film's sampler, as render() prepares it for 1 spp (main() does).
inline lancer::SampleStream pixelStream(const lancer::Scene& scene, int x, int y) {
  return scene.sampler->stream(x, y, 0u);
}
inline lancer::Ray cameraRay(const lancer::Scene& scene, int x, int y) {
  lancer::SampleStream samples = pixelStream(scene, x, y);
  return cameraRay(scene, x, y, samples);
}

inline void toRTCRay(const lancer::Ray& r, RTCRay& out) {
  out.org_x = r.origin.x, out.org_y = r.origin.y, out.org_z = r.origin.z;
  out.dir_x = r.direction.x, out.dir_y = r.direction.y, out.dir_z = r.direction.z;
  out.tnear = r.tMin, out.tfar = r.tMax, out.time = 0;
  out.mask = r.mask, out.id = 0, out.flags = 0;
}

inline void intersectInto(RTCScene handle, RTCIntersectContext& context, const RTCRay& ray, BareHit& out) {
  RTCRayHit rh;
  rh.ray = ray;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(handle, &context, &rh);
  out = {rh.hit.geomID, rh.hit.primID, rh.ray.tfar};
}

// bare: the renderer's ray generation + rtcIntersect1, ids and t stored per pixel.
double bareGenerate(const lancer::Scene& scene, int threads, std::vector<BareHit>& hits) {
  RTCScene handle = scene.embree->handle();
  int width = scene.film.width;
  return tiled(scene.film, threads, [&](int x, int y, RTCIntersectContext& context, lancer::RayCounters&) {
    RTCRay ray;
    toRTCRay(cameraRay(scene, x, y), ray);
    intersectInto(handle, context, ray, hits[size_t(y) * width + x]);
  });
}

// bare16: the same ray generation, in the renderer's 4 x 4 blocks, + one rtcIntersect16 a
// block (coherent-rays hint); ids and t stored per pixel.
double bareGenerate16(const lancer::Scene& scene, int threads, std::vector<BareHit>& hits) {
  RTCScene handle = scene.embree->handle();
  int width = scene.film.width;
  return tiledBlocks(
      scene.film, threads, [&](int bx, int by, int bxEnd, int byEnd, RTCIntersectContext& context) {
        alignas(64) RTCRayHit16 packet;
        alignas(64) int valid[16];
        int n = 0;
        for (int y = by; y < byEnd; ++y)
          for (int x = bx; x < bxEnd; ++x, ++n) {
            lancer::Ray r = cameraRay(scene, x, y);
            packet.ray.org_x[n] = r.origin.x, packet.ray.org_y[n] = r.origin.y,
            packet.ray.org_z[n] = r.origin.z;
            packet.ray.dir_x[n] = r.direction.x, packet.ray.dir_y[n] = r.direction.y,
            packet.ray.dir_z[n] = r.direction.z;
            packet.ray.tnear[n] = r.tMin, packet.ray.tfar[n] = r.tMax, packet.ray.time[n] = 0;
            packet.ray.mask[n] = r.mask, packet.ray.id[n] = 0, packet.ray.flags[n] = 0;
            packet.hit.geomID[n] = RTC_INVALID_GEOMETRY_ID;
            packet.hit.instID[0][n] = RTC_INVALID_GEOMETRY_ID;
            valid[n] = -1;
          }
        for (int k = n; k < 16; ++k) valid[k] = 0;
        rtcIntersect16(valid, handle, &context, &packet);
        n = 0;
        for (int y = by; y < byEnd; ++y)
          for (int x = bx; x < bxEnd; ++x, ++n)
            hits[size_t(y) * width + x] = {packet.hit.geomID[n], packet.hit.primID[n], packet.ray.tfar[n]};
      });
}

// precomputed: rtcIntersect1 alone over rays generated before timing.
double barePrecomputed(const lancer::Scene& scene, int threads, const std::vector<RTCRay>& rays,
                       std::vector<BareHit>& hits) {
  RTCScene handle = scene.embree->handle();
  int width = scene.film.width;
  return tiled(scene.film, threads, [&](int x, int y, RTCIntersectContext& context, lancer::RayCounters&) {
    size_t i = size_t(y) * width + x;
    intersectInto(handle, context, rays[i], hits[i]);
  });
}

// --breakdown: the engine's per-ray path rebuilt stage by stage on top of "bare", each
// stage adding one piece, so that the differences between stages say where time goes.
// stage 1: + the engine's Embree wrapper as integrators call it (isValidRay, then
//          Scene::accelerator->intersect: a virtual call into EmbreeScene::intersect,
//          context init and Ray <-> RTCRayHit copies) instead of the raw call.
double stageWrapper(const lancer::Scene& scene, int threads, std::vector<BareHit>& hits) {
  int width = scene.film.width;
  return tiled(scene.film, threads, [&](int x, int y, RTCIntersectContext&, lancer::RayCounters&) {
    lancer::Ray ray = cameraRay(scene, x, y);
    lancer::RayHit rh;
    bool hit = lancer::isValidRay(ray) && scene.accelerator->intersect(ray, rh);
    hits[size_t(y) * width + x] = {hit ? rh.geomId : RTC_INVALID_GEOMETRY_ID, rh.primId, rh.t};
  });
}
// stage 2: + Shape::surfaceHit (virtual; for the mesh: barycentric point and its error
//          bound, face normal, interpolated shading normal, uv, object-space point).
double stageSurfaceHit(const lancer::Scene& scene, int threads, std::vector<BareHit>& hits) {
  int width = scene.film.width;
  return tiled(scene.film, threads, [&](int x, int y, RTCIntersectContext&, lancer::RayCounters&) {
    lancer::Ray ray = cameraRay(scene, x, y);
    lancer::RayHit rh;
    BareHit& out = hits[size_t(y) * width + x];
    out = {RTC_INVALID_GEOMETRY_ID, 0, 0};
    if (!lancer::isValidRay(ray) || !scene.accelerator->intersect(ray, rh)) return;
    lancer::SurfaceHit sh = scene.objects[rh.geomId].shape->surfaceHit(ray, rh);
    out = {rh.geomId, rh.primId, sh.p.x + sh.ns.y + sh.objectP.z + sh.uv.x};  // keeps every field alive
  });
}
// stage 3: + the rest of the "aov" integrator (shading frame, material->diffuse, depth),
//          i.e. Integrator::trace itself, called as the renderer calls it.
double stageTrace(const lancer::RenderScene& scene, int threads, std::vector<BareHit>& hits) {
  int width = scene.film.width;
  lancer::Integrator& integrator = *scene.integrator;
  integrator.prepare(scene);  // as render() does before its tiles
  return tiled(scene.film, threads, [&](int x, int y, RTCIntersectContext&, lancer::RayCounters& counters) {
    lancer::SampleStream samples = pixelStream(scene, x, y);
    lancer::CameraRay camera;
    camera.ray = cameraRay(scene, x, y, samples);
    lancer::CameraSample cs = integrator.trace(scene, camera, samples, counters);
    hits[size_t(y) * width + x] = {cs.alpha > 0 ? 0u : RTC_INVALID_GEOMETRY_ID, 0,
                                   cs.depth + cs.albedo.x + cs.normal.y};
  });
}
// The engine itself (render()) then adds: the finiteness checks, Film::add, the per-tile
// cancel check and progress counter, thread-local RayCounters, and the film allocation
// (the last outside RenderResult::seconds).

// ---- statistics and output ----------------------------------------------------------

struct Stats {
  double median = 0, min = 0, max = 0;
};

Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  Stats s;
  if (v.empty()) return s;
  size_t n = v.size();
  s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  s.min = v.front();
  s.max = v.back();
  return s;
}

}  // namespace

int main(int argc, char** argv) try {
  Options opt = parseOptions(argc, argv);
  std::string loadBefore = loadAverage();
  const uint64_t rays = uint64_t(opt.width) * opt.height;  // 1 spp

  // ---- scene: generate, write a temporary PLY, load through lancer's scene path ----
  auto t0 = Clock::now();
  Mesh mesh = bumpySphere(opt.segments);
  size_t triangles = mesh.indices.size() / 3, vertices = mesh.positions.size();
  std::string plyPath = "/tmp/lancer_bench_primary_rays_" + std::to_string(getpid()) + ".ply";
  writeBinaryPly(plyPath, mesh);
  mesh = {};
  double generateSeconds = secondsSince(t0);

  nlohmann::ordered_json json = {
      {"lancer", 1},
      {"film",
       {{"width", opt.width},
        {"height", opt.height},
        {"spp", 1},
        {"seed", 0},
        {"filter", "box"},
        {"jitter", true},
        {"aovs", {"albedo"}}}},
      {"camera",
       {{"type", "perspective"},
        {"position", {0.0, 0.4, 3.2}},
        {"look_at", {0, 0, 0}},
        {"up", {0, 1, 0}},
        {"fov", 40}}},
      {"integrator", {{"type", "aov"}}},
      {"materials", {{"clay", {{"type", "phong"}, {"kd", {0.7, 0.6, 0.5}}, {"ks", 0.0}}}}},
      {"objects", {{{"type", "mesh"}, {"name", "bumpy sphere"}, {"file", plyPath}, {"material", "clay"}}}}};
  if (!opt.sampler.empty()) json["film"]["sampler"] = opt.sampler;
  t0 = Clock::now();
  std::unique_ptr<lancer::RenderScene> scene;
  try {
    scene = lancer::loadSceneJson(json, "<primary_rays>", "/tmp");
  } catch (...) {
    std::filesystem::remove(plyPath);
    throw;
  }
  std::filesystem::remove(plyPath);
  double loadSeconds = secondsSince(t0);
  double bvhSeconds = scene->phaseSeconds.count("bvh") ? scene->phaseSeconds.at("bvh") : 0.0;
  // Bare Embree runs on scene.embree->handle(): the engine must trace that same scene.
  if (scene->accelerator != scene->embree.get())
    throw lancer::Error("the scene's accelerator is not its Embree scene");
  scene->sampler->prepare(opt.width, opt.height, 1,
                          scene->film.seed);  // as render() will, for the bare kernels

  // ---- the kernels: one warm-up each, then `runs` rounds, interleaved ----
  std::vector<RTCRay> precomputedRays(rays);
  tbb::parallel_for(0, opt.height, [&](int y) {
    for (int x = 0; x < opt.width; ++x)
      toRTCRay(cameraRay(*scene, x, y), precomputedRays[size_t(y) * opt.width + x]);
  });
  std::vector<BareHit> bareHits(rays), bare16Hits(rays), precomputedHits(rays), stageHits(rays);

  lancer::RenderOptions renderOptions{1, opt.threads};
  std::unique_ptr<lancer::RenderResult> lastRender;
  std::vector<double> engineWallT;
  struct Kernel {
    std::string key, name;
    std::function<double()> run;
    std::vector<double> seconds;
  };
  std::vector<Kernel> kernels;
  auto wanted = [&](const std::string& key) { return opt.only.empty() || opt.only == key; };
  if (wanted("engine"))
    kernels.push_back({"engine", "engine: render(), aov integrator", [&] {
                         lancer::RenderControl control;
                         lastRender.reset();
                         auto start = Clock::now();
                         lastRender = std::make_unique<lancer::RenderResult>(
                             lancer::render(*scene, renderOptions, control));
                         engineWallT.push_back(secondsSince(start));
                         return lastRender->seconds;
                       }});
  if (wanted("bare"))
    kernels.push_back({"bare", "bare: same ray generation + rtcIntersect1",
                       [&] { return bareGenerate(*scene, opt.threads, bareHits); }});
  if (wanted("bare16"))
    kernels.push_back({"bare16", "bare: same ray generation + rtcIntersect16",
                       [&] { return bareGenerate16(*scene, opt.threads, bare16Hits); }});
  if (wanted("precomputed"))
    kernels.push_back({"precomputed", "bare: rtcIntersect1 over precomputed rays", [&] {
                         return barePrecomputed(*scene, opt.threads, precomputedRays, precomputedHits);
                       }});
  if (opt.breakdown) {
    kernels.push_back({"wrapper", "  + accelerator->intersect (EmbreeScene)",
                       [&] { return stageWrapper(*scene, opt.threads, stageHits); }});
    kernels.push_back({"surface_hit", "  + Shape::surfaceHit",
                       [&] { return stageSurfaceHit(*scene, opt.threads, stageHits); }});
    kernels.push_back({"trace", "  + rest of Integrator::trace (= trace)",
                       [&] { return stageTrace(*scene, opt.threads, stageHits); }});
  }
  auto find = [&](const std::string& key) -> Kernel* {
    for (Kernel& k : kernels)
      if (k.key == key) return &k;
    return nullptr;
  };
  bool runEngine = find("engine"), runBare = find("bare"), runPre = find("precomputed"),
       runBare16 = find("bare16");
  for (Kernel& k : kernels) k.run();  // warm-up
  engineWallT.clear();
  for (int run = 0; run < opt.runs; ++run) {
    CALLGRIND_START_INSTRUMENTATION;
    for (Kernel& k : kernels) k.seconds.push_back(k.run());
    CALLGRIND_STOP_INSTRUMENTATION;
  }

  // ---- checks ----
  auto hitCount = [&](const std::vector<BareHit>& h) {
    return uint64_t(std::count_if(h.begin(), h.end(),
                                  [](const BareHit& b) { return b.geomId != RTC_INVALID_GEOMETRY_ID; }));
  };
  int64_t engineHits = -1, maskMismatches = -1, depthMismatches = -1, idMismatches = -1, preMismatches = -1,
          bare16Mismatches = -1;
  double maxDepthRelError = 0;
  if (runBare) {
    const Vec3f forward = scene->camera->forward();
    if (runEngine) {
      // The timed render's own output: alpha (hit mask) and depth, against bare Embree.
      lancer::ImageChannels img = lastRender->film.resolve(1, {"depth"});  // R,G,B,A,Z
      engineHits = maskMismatches = depthMismatches = 0;
      for (size_t i = 0; i < rays; ++i) {
        bool engineHit = img.pixels[5 * i + 3] > 0, bareHit = bareHits[i].geomId != RTC_INVALID_GEOMETRY_ID;
        engineHits += engineHit;
        if (engineHit != bareHit) {
          ++maskMismatches;
          continue;
        }
        if (!bareHit) continue;
        const RTCRay& r = precomputedRays[i];
        float bareDepth = bareHits[i].t * lancer::dot(Vec3f(r.dir_x, r.dir_y, r.dir_z), forward);
        double rel =
            std::abs(double(img.pixels[5 * i + 4]) - bareDepth) / std::max(1e-6, double(std::abs(bareDepth)));
        maxDepthRelError = std::max(maxDepthRelError, rel);
        if (rel > 1e-4) ++depthMismatches;
      }
      // An untimed render whose integrator writes the engine's hit ids: geomID/primID per pixel.
      std::unique_ptr<lancer::Integrator> aov = std::move(scene->integrator);
      scene->integrator = std::make_unique<HitIdIntegrator>();
      lancer::RenderControl control;
      lancer::RenderResult ids = lancer::render(*scene, renderOptions, control);
      scene->integrator = std::move(aov);
      lancer::ImageChannels idImg = ids.film.resolve(1, {});  // R,G,B,A
      idMismatches = 0;
      for (size_t i = 0; i < rays; ++i) {
        const float* p = &idImg.pixels[4 * i];
        bool hit = p[3] > 0;
        uint32_t g = hit ? uint32_t(p[0]) : RTC_INVALID_GEOMETRY_ID, prim = hit ? uint32_t(p[1]) : 0;
        const BareHit& b = bareHits[i];
        if (g != b.geomId || (hit && prim != b.primId)) ++idMismatches;
      }
    }
    if (runBare16) {
      bare16Mismatches = 0;
      for (size_t i = 0; i < rays; ++i)
        if (bareHits[i].geomId != bare16Hits[i].geomId ||
            (bareHits[i].geomId != RTC_INVALID_GEOMETRY_ID &&
             (bareHits[i].primId != bare16Hits[i].primId || bareHits[i].t != bare16Hits[i].t)))
          ++bare16Mismatches;
    }
    if (runPre) {
      preMismatches = 0;
      for (size_t i = 0; i < rays; ++i)
        if (bareHits[i].geomId != precomputedHits[i].geomId ||
            (bareHits[i].geomId != RTC_INVALID_GEOMETRY_ID &&
             bareHits[i].primId != precomputedHits[i].primId))
          ++preMismatches;
    }
  }

  // ---- report ----
  std::string loadAfter = loadAverage();
  auto statsOf = [&](const std::string& key) {
    Kernel* k = find(key);
    return k ? stats(k->seconds) : Stats{};
  };
  Stats eng = statsOf("engine"), engWall = stats(engineWallT), bare = statsOf("bare"),
        pre = statsOf("precomputed"), bare16 = statsOf("bare16");
  auto mrays = [&](double s) { return s > 0 ? double(rays) / s / 1e6 : 0.0; };
  auto ratio = [](const Stats& num, const Stats& den) {
    return num.median > 0 && den.median > 0 ? num.median / den.median : 0.0;
  };
  double ratioBare = ratio(bare, eng), ratioPre = ratio(pre, eng), ratioBarePre = ratio(pre, bare);
  double ratioBareWall = ratio(bare, engWall), ratioBare16 = ratio(bare16, eng),
         ratioBare16Bare = ratio(bare16, bare);
  double ratioPaired = 0;
  if (runEngine && runBare) {
    std::vector<double> perRound;
    for (int i = 0; i < opt.runs; ++i)
      perRound.push_back(find("bare")->seconds[i] / find("engine")->seconds[i]);
    ratioPaired = stats(perRound).median;
  }

  std::printf(
      "primary_rays: %dx%d, 1 spp, box-filter jitter, sampler %s, %d threads, %zu triangles (%zu vertices), "
      "median of %d runs after 1 warm-up\n",
      opt.width, opt.height, scene->film.sampler.c_str(), opt.threads, triangles, vertices, opt.runs);
  std::printf("machine: %s, %u hardware threads; load average before %s, after %s\n", cpuModel().c_str(),
              std::thread::hardware_concurrency(), loadBefore.c_str(), loadAfter.c_str());
  std::printf("scene: generate + write PLY %.2f s, loadSceneJson %.2f s (BVH %.2f s)\n", generateSeconds,
              loadSeconds, bvhSeconds);
  std::printf("\n%-46s %9s %9s %9s %9s %10s\n", "kernel", "median s", "min s", "max s", "ns/ray", "Mrays/s");
  // ns/ray: thread-nanoseconds per ray (median seconds x threads / rays).
  auto row = [&](const std::string& name, const Stats& s) {
    if (s.median > 0)
      std::printf("%-46s %9.4f %9.4f %9.4f %9.1f %10.2f\n", name.c_str(), s.median, s.min, s.max,
                  s.median * opt.threads / double(rays) * 1e9, mrays(s.median));
  };
  for (const Kernel& k : kernels) {
    row(k.name, stats(k.seconds));
    if (k.key == "engine") row("  (wall time of the render() call)", engWall);
  }
  std::printf("\n");
  if (ratioBare > 0)
    std::printf("ratio engine / bare (generate + intersect): %.3f   (target >= 1.0)\n", ratioBare);
  if (ratioBareWall > 0)
    std::printf("  the same with render()'s wall time:       %.3f   (includes the film allocation)\n",
                ratioBareWall);
  if (ratioBare16 > 0)
    std::printf("ratio engine / bare rtcIntersect16:        %.3f   (packets of 4 x 4 pixels)\n", ratioBare16);
  if (ratioBare16Bare > 0)
    std::printf("ratio bare rtcIntersect1 / rtcIntersect16:  %.3f   (what packets save bare Embree)\n",
                ratioBare16Bare);
  if (ratioPre > 0) std::printf("ratio engine / bare (precomputed rays):     %.3f\n", ratioPre);
  if (ratioBarePre > 0)
    std::printf("ratio bare / precomputed:                   %.3f   (the cost of making the rays)\n",
                ratioBarePre);
  // On a busy machine the fastest run is the least disturbed one: the ratio of minima
  // is the steadier figure there (the load average is printed above).
  if (eng.min > 0 && bare.min > 0)
    std::printf("ratio engine / bare, fastest runs:          %.3f\n", bare.min / eng.min);
  if (ratioPaired > 0)
    std::printf(
        "ratio engine / bare, median of per-round:   %.3f   (each round's two runs are adjacent in time)\n",
        ratioPaired);
  if (opt.breakdown && runBare && runEngine) {
    // Each stage's extra cost over the previous one, in thread-ns per ray.
    std::printf("\nbreakdown (thread-ns per ray added by each stage):\n");
    const char* order[] = {"bare", "wrapper", "surface_hit", "trace", "engine"};
    const char* what[] = {"", "accelerator->intersect wrapper", "Shape::surfaceHit",
                          "rest of the aov integrator", "render loop: checks, Film::add, counters"};
    double previous = 0;
    for (int i = 0; i < 5; ++i) {
      double ns = statsOf(order[i]).median * opt.threads / double(rays) * 1e9;
      if (i > 0) std::printf("  %-44s %+8.1f\n", what[i], ns - previous);
      previous = ns;
    }
    double wallNs = engWall.median * opt.threads / double(rays) * 1e9;
    std::printf("  %-44s %+8.1f\n", "film allocation etc. (render() wall time)", wallNs - previous);
  }
  std::printf("\nhit pixels: bare %llu", (unsigned long long)hitCount(bareHits));
  if (runEngine && runBare) std::printf(", engine %lld", (long long)engineHits);
  std::printf(" of %llu\n", (unsigned long long)rays);
  if (runEngine && runBare) {
    std::printf(
        "engine vs bare: hit-mask mismatches %lld, geomID/primID mismatches %lld, depth mismatches (rel > "
        "1e-4) %lld (max rel %.2g)\n",
        (long long)maskMismatches, (long long)idMismatches, (long long)depthMismatches, maxDepthRelError);
  }
  if (runPre && runBare)
    std::printf("bare vs precomputed: geomID/primID mismatches %lld\n", (long long)preMismatches);
  if (runBare16 && runBare)
    std::printf("bare rtcIntersect1 vs rtcIntersect16: geomID/primID/t mismatches %lld\n",
                (long long)bare16Mismatches);

  auto figures = [&](const Stats& s) {
    return nlohmann::ordered_json{
        {"median_s", s.median}, {"min_s", s.min}, {"max_s", s.max}, {"mrays_per_s", mrays(s.median)}};
  };
  nlohmann::ordered_json out = {{"benchmark", "primary_rays"},
                                {"width", opt.width},
                                {"height", opt.height},
                                {"spp", 1},
                                {"sampler", scene->film.sampler},
                                {"threads", opt.threads},
                                {"runs", opt.runs},
                                {"triangles", triangles},
                                {"rays", rays},
                                {"bvh_s", bvhSeconds},
                                {"load_average_before", loadBefore},
                                {"load_average_after", loadAfter}};
  for (const Kernel& k : kernels)
    out[k.key == "precomputed" ? "bare_precomputed" : k.key] = figures(stats(k.seconds));
  if (runEngine) out["engine"]["wall_median_s"] = engWall.median;
  if (ratioBare > 0) out["ratio_engine_over_bare"] = ratioBare;
  if (eng.min > 0 && bare.min > 0) out["ratio_engine_over_bare_min"] = bare.min / eng.min;
  if (ratioPaired > 0) out["ratio_engine_over_bare_paired"] = ratioPaired;
  if (ratioBareWall > 0) out["ratio_engine_wall_over_bare"] = ratioBareWall;
  if (ratioPre > 0) out["ratio_engine_over_precomputed"] = ratioPre;
  if (runBare) out["hit_pixels_bare"] = hitCount(bareHits);
  if (runEngine && runBare) {
    out["hit_pixels_engine"] = engineHits;
    out["hit_mask_mismatches"] = maskMismatches;
    out["id_mismatches"] = idMismatches;
    out["depth_mismatches"] = depthMismatches;
  }
  if (runPre && runBare) out["precomputed_id_mismatches"] = preMismatches;
  if (runBare16 && runBare) out["bare16_mismatches"] = bare16Mismatches;
  if (ratioBare16 > 0) out["ratio_engine_over_bare16"] = ratioBare16;
  if (ratioBare16Bare > 0) out["ratio_bare_over_bare16"] = ratioBare16Bare;
  std::printf("%s\n", out.dump().c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "primary_rays: %s\n", e.what());
  return 1;
}
