// The render loop: tiles of the film scheduled over TBB, samples keyed by
// (seed, pixel, sample index) so that the image is the same for any thread count.
#pragma once
#include <atomic>
#include <cstdint>

#include "core/film/film.h"
#include "core/render/render_scene.h"

namespace lancer {

struct RenderOptions {
  int spp = 0;      // 0: the film's spp
  int threads = 0;  // 0: every core
};

// Shared between the render and whoever watches it (progress bar, Python callback).
// While a pass runs, passIndex names it (into scene.passes) and passDone/passTotal count
// its units; -1 once the tiles run.
struct RenderControl {
  std::atomic<bool> cancel{false};
  std::atomic<int64_t> pixelsDone{0};
  std::atomic<int64_t> pixelsTotal{0};
  std::atomic<int> passIndex{-1};
  std::atomic<int64_t> passDone{0};
  std::atomic<int64_t> passTotal{0};
};

// One pass of a render, for the report.
struct PassRecord {
  std::string name, type;
  double seconds = 0;
  bool cacheable = false, reused = false;
  std::string key;  // the cache key (empty when not cacheable)
  bool afterImage = false;  // an image pass (core/passes/image_pass.h), run after the tiles
  nlohmann::ordered_json summary;  // the result's own figures (PassResult::summary), or null
};

struct RenderResult {
  Film film;
  int spp = 0;
  int threads = 0;
  RayCounters rays;
  double seconds = 0;      // the tiles
  double passSeconds = 0;  // every pass, and the integrator's prepare
  double imagePassSeconds = 0;  // the image passes, after the tiles
  std::vector<PassRecord> passes;
};

// Runs the scene's passes (or reads them from the cache), prepares the integrator, renders
// the tiles, then runs the image passes, all inside one task arena of options.threads.
// Throws Cancelled when control.cancel is set during a pass, the tiles or an image pass.
RenderResult render(const RenderScene& scene, const RenderOptions& options, RenderControl& control);

// The most threads a render takes (--threads, render(threads=)): far above the cores of
// any machine lancer runs on, and a bound below which TBB's arena and global_control are
// safe (a request of 10^9 threads made them crash).
constexpr int kMaxThreads = 1024;

// Number of threads a render with `requested` threads (0: all) uses; an Error beyond
// kMaxThreads or below 0.
int resolveThreadCount(int requested);

}  // namespace lancer
