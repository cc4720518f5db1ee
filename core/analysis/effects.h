// Scene analysis: which effects this scene calls for, and why. Runs on the built
// scene (so it sees validated values, not raw JSON) before any pass or pixel; the
// integrators test the resulting flags, so an effect that is not called for costs
// nothing, and the report lists every effect with its reason.
#pragma once
#include "core/scene/scene.h"

namespace lancer {

Effects analyseEffects(const Scene& scene);

}  // namespace lancer
