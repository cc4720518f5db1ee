#include "core/integrators/shadow_rays.h"

#include <limits>

#include "core/effects/core_effects.h"
#include "core/integrators/visibility.h"
#include "core/math/float_error.h"
#include "core/media/tracking.h"

namespace lancer {

namespace {

// The shadow ray towards a light sample, from p (error box pError, normal ng).
[[gnu::always_inline]] inline Ray shadowRay(const Vec3f& p, const Vec3f& pError, const Vec3f& ng,
                                            const LightSample& ls) {
  Ray r;
  r.origin = offsetRayOrigin(p, pError, ng, ls.wi);
  r.mask = kShadowRayMask;
  if (ls.atInfinity) {
    r.direction = ls.wi;
  } else {
    // Aim at the light point moved off its own surface, and stop just before it.
    Vec3f target =
        isBlack(ls.pLightError) ? ls.pLight : offsetRayOrigin(ls.pLight, ls.pLightError, ls.nLight, -ls.wi);
    r.direction = target - r.origin;
    r.tMax = nextFloatDown(1.0f);
  }
  return r;
}

}  // namespace

float shadowTransmittance(const Scene& scene, const Vec3f& p, const Vec3f& pError, const Vec3f& ng,
                          const LightSample& ls, RayCounters& counters) {
  Ray r = shadowRay(p, pError, ng, ls);
  ++counters.shadow;
  if (!isValidRay(r)) {
    ++counters.invalid;
    return 0;
  }
  if (!scene.effects.runs(effects::kTransparentShadows) && !scene.effects.runs(effects::kAlphaCutouts))
    return scene.accelerator->occluded(r) ? 0.0f : 1.0f;
  float transmittance = 1;
  for (int segment = 0; segment < 64; ++segment) {
    RayHit rh;
    if (!intersectSurface(scene, r, rh)) return transmittance;
    const SceneObject& object = scene.objectOf(rh);
    const Transparency& transparency = object.material->transparency;
    if (!scene.effects.runs(effects::kTransparentShadows) || !transparency.enabled()) return 0;
    SurfaceHit hit = object.shape->surfaceHit(r, rh);
    Vec3f d = normalize(r.direction);
    float t = transparency.at(dot(hit.ns, d), pointQuery(object, hit));
    if (t <= 0) return 0;
    transmittance *= t;
    // Continue from just past the surface, towards the same end point.
    Vec3f end = r.origin + r.direction * r.tMax;
    r.origin = offsetRayOrigin(hit.p, hit.pError, hit.ng, d);
    if (!ls.atInfinity) {
      r.direction = end - r.origin;
      if (dot(r.direction, d) <= 0) return transmittance;
      r.tMax = 1.0f;
    }
  }
  return transmittance;
}

Color shadowTransmittanceInMedia(const Scene& scene, const Vec3f& p, const Vec3f& pError, const Vec3f& ng,
                                 const LightSample& ls, MediumId medium, SampleStream& samples,
                                 RayCounters& counters) {
  Ray r = shadowRay(p, pError, ng, ls);
  ++counters.shadow;
  if (!isValidRay(r)) {
    ++counters.invalid;
    return Color(0.f);
  }
  const Vec3f d = normalize(r.direction);
  const Vec3f end = r.origin + r.direction * r.tMax;  // the light end (finite lights)
  Color transmittance(1.f);
  for (int crossing = 0; crossing < 256; ++crossing) {
    const Vec3f start = r.origin;
    RayHit rh;
    bool hit = intersectSurfaceOrBoundary(scene, r, rh);  // may move r past cut-outs
    if (const Medium* m = scene.medium(medium)) {
      float distance = hit ? length(r.origin + r.direction * rh.t - start)
                           : (ls.atInfinity ? std::numeric_limits<float>::infinity() : length(end - start));
      transmittance *= lancer::transmittance(*m, start, d, distance, samples);
      if (isBlack(transmittance)) return transmittance;
    }
    if (!hit) return transmittance;
    const SceneObject& object = scene.objectOf(rh);
    const Material& material = *object.material;
    SurfaceHit hitRecord = object.shape->surfaceHit(r, rh);
    if (!material.nullSurface) {
      if (!scene.effects.runs(effects::kTransparentShadows) || !material.transparency.enabled())
        return Color(0.f);
      float t = material.transparency.at(dot(hitRecord.ns, d), pointQuery(object, hitRecord));
      if (t <= 0) return Color(0.f);
      transmittance *= t;
    }
    medium = object.crossedMedium(dot(hitRecord.ng, d) < 0, medium);
    r.origin = offsetRayOrigin(hitRecord.p, hitRecord.pError, hitRecord.ng, d);
    r.tMin = 0;
    if (ls.atInfinity) {
      r.tMax = std::numeric_limits<float>::infinity();
    } else {
      r.direction = end - r.origin;
      if (dot(r.direction, d) <= 0) return transmittance;
      r.tMax = 1.0f;
    }
  }
  return transmittance;
}

}  // namespace lancer
