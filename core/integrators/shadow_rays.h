// Shadow rays, shared by the integrators: the visibility of a light sample from a point.
#pragma once
#include "core/integrators/integrator.h"

namespace lancer {

// 1 when nothing blocks the light sample ls seen from p (error box pError, geometric
// normal ng), 0 when an opaque surface does. When the scene calls for transparent
// shadows, surfaces with a `transparency` pass the light attenuated by t (at most 64 of
// them); kt surfaces stay opaque (no caustics). Counts the shadow ray (and any invalid ray).
float shadowTransmittance(const Scene& scene, const Vec3f& p, const Vec3f& pError, const Vec3f& ng,
                          const LightSample& ls, RayCounters& counters);

}  // namespace lancer
