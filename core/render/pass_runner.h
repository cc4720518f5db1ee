// Runs a scene's passes for render(): each one from the cache when it is cacheable and
// its key is there, else computed (and then written to the cache), its result kept in
// scene.passResults under the pass's name. Called inside render()'s task arena.
#pragma once
#include <vector>

#include "core/render/renderer.h"

namespace lancer {

// Throws Cancelled when control.cancel is set while a pass runs; a cancelled pass's
// result is neither kept nor cached.
std::vector<PassRecord> runPasses(const Scene& scene, RenderControl& control, int threads);

}  // namespace lancer
