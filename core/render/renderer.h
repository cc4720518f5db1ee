// The render loop: tiles of the film scheduled over TBB, samples keyed by
// (seed, pixel, sample index) so that the image is the same for any thread count.
#pragma once
#include <atomic>
#include <cstdint>

#include "core/film/film.h"
#include "core/integrators/integrator.h"
#include "core/scene/scene.h"

namespace lancer {

struct RenderOptions {
  int spp = 0;      // 0: the film's spp
  int threads = 0;  // 0: every core
};

// Shared between the render and whoever watches it (progress bar, Python callback).
struct RenderControl {
  std::atomic<bool> cancel{false};
  std::atomic<int64_t> pixelsDone{0};
  std::atomic<int64_t> pixelsTotal{0};
};

struct RenderResult {
  Film film;
  int spp = 0;
  int threads = 0;
  RayCounters rays;
  double seconds = 0;
};

// Throws Cancelled when control.cancel is set during the render.
RenderResult render(const Scene& scene, const RenderOptions& options, RenderControl& control);

// Number of threads a render with `requested` threads (0: all) uses.
int resolveThreadCount(int requested);

}  // namespace lancer
