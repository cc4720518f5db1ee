// Scene analysis: which effects this scene calls for, and why. Runs on the built scene
// (so it sees validated values, not raw JSON) before any pass or pixel. The core
// declares the report's entries, the integrator what it handles, and every part of the
// scene (materials in use, lights, objects, camera, media, passes) what it needs; the
// analysis itself names no part's type. Integrators test the resulting flags, so an
// effect that is not called for costs nothing, and the report lists every effect with
// its reason.
#pragma once
#include "core/scene/scene.h"

namespace lancer {

class Integrator;

// The report's name of a light: "lights[0] (point 'key')"; its shadow-ray entry is
// "shadow_rays " + this.
std::string lightLabel(const Light& light, size_t index);

// Fills scene.effects and scene.shadowRays.
void analyseEffects(Scene& scene, const Integrator& integrator);

}  // namespace lancer
