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

// The visibility of a light sample under its light's `shadow_method`: the method's
// answer when the light has one (a deep shadow map), else the traced shadowTransmittance
// above. For lights with the default `ray` this costs one pointer test.
inline float lightTransmittance(const Scene& scene, const Light& light, const Vec3f& p, const Vec3f& pError,
                                const Vec3f& ng, const LightSample& ls, RayCounters& counters) {
  if (light.shadowMethod) return light.shadowMethod->transmittance(scene, p, pError, ng, ls, counters);
  return shadowTransmittance(scene, p, pError, ng, ls, counters);
}

// The same through media (path, when the analysis runs media): the shadow ray starts in
// `medium` and multiplies in each medium's transmittance (residual ratio tracking,
// core/media/tracking.h) segment by segment; it crosses null surfaces (and transparent
// ones, attenuated by t), taking the medium on their far side when they are a medium
// transition. From a point inside a medium pass pError = ng = 0. Any other surface blocks.
Color shadowTransmittanceInMedia(const Scene& scene, const Vec3f& p, const Vec3f& pError, const Vec3f& ng,
                                 const LightSample& ls, MediumId medium, SampleStream& samples,
                                 RayCounters& counters);

// The visibility of a light sample from p in `medium` under the light's shadow method,
// when the method holds the media (a deep shadow map built with them: one lookup answers
// for surfaces and media alike); else traced through the media as above. light may be
// null (an emitting surface without a Light of its own).
inline Color lightTransmittanceInMedia(const Scene& scene, const Light* light, const Vec3f& p,
                                       const Vec3f& pError, const Vec3f& ng, const LightSample& ls,
                                       MediumId medium, SampleStream& samples, RayCounters& counters) {
  if (light && light->shadowMethod && light->shadowMethod->holdsMedia())
    return Color(light->shadowMethod->transmittance(scene, p, pError, ng, ls, counters));
  return shadowTransmittanceInMedia(scene, p, pError, ng, ls, medium, samples, counters);
}

}  // namespace lancer
