#include "core/render/renderer.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/effects/core_effects.h"
#include "core/error.h"
#include "core/geometry/accelerator.h"
#include "core/render/film_layer.h"
#include "core/render/pass_runner.h"

namespace lancer {

namespace {

// Zeroes what is not finite in a sample, counting it (NaN and Inf must not reach the
// film). One test on the common path: a sum is finite only if each of its terms is, so
// only a sample whose sum is not (or overflows) is checked value by value.
void keepFinite(CameraSample& cs, RayCounters& counters) {
  const Color &r = cs.radiance, &a = cs.albedo, &n = cs.normal;
  if (std::isfinite(r.x + r.y + r.z + a.x + a.y + a.z + n.x + n.y + n.z + cs.depth)) return;
  if (!isFinite(cs.radiance)) {
    ++counters.nonFinite;
    cs.radiance = Color(0.f);
  }
  if (!isFinite(cs.albedo) || !isFinite(cs.normal) || !std::isfinite(cs.depth)) {
    ++counters.nonFinite;
    cs.albedo = cs.normal = Color(0.f);
    cs.depth = 0;
  }
}

}  // namespace

int resolveThreadCount(int requested) {
  // The front ends check first with their own option names; this is the core's guard.
  if (requested < 0 || requested > kMaxThreads)
    throw Error("threads: expected 0 (every core) to " + std::to_string(kMaxThreads) + ", got " +
                std::to_string(requested));
  return requested > 0 ? requested : std::min(kMaxThreads, tbb::info::default_concurrency());
}

RenderResult render(const RenderScene& scene, const RenderOptions& options, RenderControl& control) {
  const FilmSettings& fs = scene.film;
  int spp = options.spp > 0 ? options.spp : fs.spp;
  int threads = resolveThreadCount(options.threads);
  int x0 = 0, y0 = 0, x1 = fs.width, y1 = fs.height;
  if (fs.hasCrop) x0 = fs.crop[0], y0 = fs.crop[1], x1 = fs.crop[2], y1 = fs.crop[3];

  constexpr int kTile = 16;
  int tilesX = (x1 - x0 + kTile - 1) / kTile, tilesY = (y1 - y0 + kTile - 1) / kTile;
  bool variance = std::find(fs.aovs.begin(), fs.aovs.end(), "variance") != fs.aovs.end();
  RenderResult result{Film(fs.width, fs.height, variance), spp, threads, {}, 0};
  control.pixelsDone = 0;
  control.pixelsTotal = int64_t(x1 - x0) * (y1 - y0);
  tbb::enumerable_thread_specific<RayCounters> counters;
  const Camera& camera = *scene.camera;
  Integrator& integrator = *scene.integrator;
  Film& film = result.film;
  // With n jittered samples a pixel, each sample's footprint is about 1/sqrt(n) of the
  // pixel: the pixel filter averages the rest. Not below 1/8, where lookups would alias
  // again; a whole pixel when every sample sits at the centre (no jitter).
  const float differentialScale = fs.jitter ? std::max(0.125f, 1.0f / std::sqrt(float(spp))) : 1.0f;

  // Embree builds and traces on TBB too: a global_control caps both at `threads`.
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  tbb::task_arena arena(threads);
  // Passes, then the shadow methods' and the integrator's preparation, under the same arena and cancel as
  // tiles.
  auto passStart = std::chrono::steady_clock::now();
  Sampler& sampler = *scene.sampler;
  sampler.prepare(fs.width, fs.height, spp, fs.seed);
  arena.execute([&] {
    result.passes = runPasses(scene, control, threads);
    for (const auto& light : scene.lights)  // shadow methods find their pass results once
      if (light->shadowMethod) light->shadowMethod->prepare(scene);
    integrator.prepare(scene);
  });
  result.passSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - passStart).count();

  // The camera ray of a sample of pixel (x, y), from the first dimensions of its stream.
  const bool differentials = scene.effects.runs(effects::kRayDifferentials);
  auto makeCameraRay = [&](int x, int y, SampleStream& samples, CameraRay& cr) {
    Vec2f offset = fs.jitter ? sampleFilter(fs.filter, samples) : Vec2f(0, 0);
    Vec2f lens = samples.next2D();
    Vec2f filmPoint{x + 0.5f + offset.x, y + 0.5f + offset.y};
    cr.ray = camera.generateRay(filmPoint, lens);
    if (differentials)
      cr.differential = camera.generateDifferential(filmPoint, lens, cr.ray, differentialScale);
  };
  // Camera rays in packets, for integrators that take their traced hits: the tile in blocks
  // of 4 x 4 pixels, one packet a sample index. Each pixel still takes its samples in order,
  // so that its sums, and the image, are those of the one-ray loop.
  const bool packets = integrator.takesTracedCameraRays();
  const Accelerator& accelerator = *scene.accelerator;
  auto renderBlocks = [&](int tx, int ty, int txEnd, int tyEnd, RayCounters& local) {
    constexpr int kBlock = 4;
    static_assert(kBlock * kBlock == Accelerator::kPacketSize);
    CameraRay lanes[kBlock * kBlock];
    SampleStream streams[kBlock * kBlock];
    Ray rays[kBlock * kBlock];
    RayHit hits[kBlock * kBlock];
    bool found[kBlock * kBlock];
    for (int by = ty; by < tyEnd; by += kBlock)
      for (int bx = tx; bx < txEnd; bx += kBlock) {
        // Lane k is pixel (bx + k % w, by + k / w) of the block's w x h.
        const int w = std::min(kBlock, txEnd - bx), n = w * std::min(kBlock, tyEnd - by);
        for (int s = 0; s < spp; ++s) {
          for (int k = 0; k < n; ++k) {
            streams[k] = sampler.stream(bx + k % w, by + k / w, uint32_t(s));
            makeCameraRay(bx + k % w, by + k / w, streams[k], lanes[k]);
            rays[k] = lanes[k].ray;
          }
          accelerator.intersectPacket(rays, n, hits, found);
          for (int k = 0; k < n; ++k) {
            lanes[k].traced = true;
            lanes[k].found = found[k];
            if (found[k]) lanes[k].hit = hits[k];
            CameraSample cs = integrator.trace(scene, lanes[k], streams[k], local);
            keepFinite(cs, local);
            film.add(bx + k % w, by + k / w, cs);
          }
        }
      }
  };

  auto start = std::chrono::steady_clock::now();
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<int>(0, tilesX * tilesY, 1), [&](const tbb::blocked_range<int>& range) {
          RayCounters& local = counters.local();
          for (int tile = range.begin(); tile != range.end(); ++tile) {
            if (control.cancel.load(std::memory_order_relaxed)) return;
            int tx = x0 + (tile % tilesX) * kTile, ty = y0 + (tile / tilesX) * kTile;
            int txEnd = std::min(tx + kTile, x1), tyEnd = std::min(ty + kTile, y1);
            if (packets)
              renderBlocks(tx, ty, txEnd, tyEnd, local);
            else
              for (int y = ty; y < tyEnd; ++y)
                for (int x = tx; x < txEnd; ++x)
                  for (int s = 0; s < spp; ++s) {
                    SampleStream samples = sampler.stream(x, y, uint32_t(s));
                    CameraRay cr;
                    makeCameraRay(x, y, samples, cr);
                    CameraSample cs = integrator.trace(scene, cr, samples, local);
                    keepFinite(cs, local);
                    film.add(x, y, cs);
                  }
            control.pixelsDone.fetch_add(int64_t(txEnd - tx) * (tyEnd - ty), std::memory_order_relaxed);
          }
        });
  });
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (control.cancel.load()) throw Cancelled();
  for (const RayCounters& c : counters) result.rays += c;

  // Image passes: light added into the finished tiles (core/passes/image_pass.h).
  if (!scene.imagePasses.empty()) {
    const int window[4] = {x0, y0, x1, y1};
    FilmLayer layer(film, spp, window);
    auto imageStart = std::chrono::steady_clock::now();
    arena.execute([&] {
      for (const auto& pass : scene.imagePasses) {
        auto passStart = std::chrono::steady_clock::now();
        control.passDone = 0;
        control.passTotal = 0;
        PassContext context(control.cancel, control.passDone, control.passTotal, threads);
        pass->run(scene, layer, context);
        if (control.cancel.load()) throw Cancelled();
        PassRecord record{pass->name, pass->type, 0, false, false, "", true};
        record.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - passStart).count();
        result.passes.push_back(record);
      }
    });
    result.imagePassSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - imageStart).count();
    result.rays.nonFinite += layer.nonFinite();
  }
  return result;
}

}  // namespace lancer
