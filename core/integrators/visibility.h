// Alpha cut-outs: where a material's `alpha` is 0 its surface is not there. Camera,
// secondary and shadow rays all find surfaces through these functions, so a leaf's
// shadow has the leaf's holes. Between 0 and 1 a point is kept with probability alpha,
// decided by a hash of the point on the surface (not of the ray): every ray agrees on
// which points exist, and a pixel's samples average them to the coverage alpha.
#pragma once
#include "core/effects/core_effects.h"
#include "core/integrators/integrator.h"  // RayCounters
#include "core/scene/scene.h"

namespace lancer {

// A texture query at a hit without footprint or perturbation (point lookups for alpha
// and for transparency along shadow rays; shadeHit adds the footprint). n: the outward
// shading normal the object shades with (hit.ns, or hit.ng when flat).
TextureQuery pointQuery(const SceneObject& object, const SurfaceHit& hit);
void fillPointQuery(const SceneObject& object, const SurfaceHit& hit, const Vec3f& n, TextureQuery& q);

// Whether the surface point `hit` of `object` is cut out.
bool cutsOut(const SceneObject& object, const SurfaceHit& hit);

// The closest hit along ray that is not cut out. When cut-outs are skipped, ray is moved
// to start past the last one (same direction and end), so that surfaceHit(ray, rh)
// holds for the returned hit.
// (Inline: every camera and secondary ray passes here, and most scenes have no cut-outs.)
// stopAtNull: a null surface (a medium boundary, whose alpha is 0) is returned, not skipped.
bool continuePastCutouts(const Scene& scene, Ray& ray, RayHit& rh, bool stopAtNull = false);
inline bool intersectSurface(const Scene& scene, Ray& ray, RayHit& rh) {
  if (!scene.accelerator->intersect(ray, rh)) return false;
  return !scene.effects.runs(effects::kAlphaCutouts) || continuePastCutouts(scene, ray, rh);
}
// As intersectSurface, but null surfaces are hits: integrators that track media see every
// boundary they cross (path when the analysis runs media, and its shadow rays).
inline bool intersectSurfaceOrBoundary(const Scene& scene, Ray& ray, RayHit& rh) {
  if (!scene.accelerator->intersect(ray, rh)) return false;
  return !scene.effects.runs(effects::kAlphaCutouts) || continuePastCutouts(scene, ray, rh, true);
}
// intersectSurface (or, stopAtNull, intersectSurfaceOrBoundary) for a camera ray: the hit
// the renderer traced in a packet when it did, else a trace of its own. ray starts as
// camera.ray (a valid ray).
inline bool intersectCameraRay(const Scene& scene, const CameraRay& camera, Ray& ray, RayHit& rh,
                               bool stopAtNull = false) {
  if (camera.traced) {
    if (!camera.found) return false;
    rh = camera.hit;
  } else if (!scene.accelerator->intersect(ray, rh)) {
    return false;
  }
  return !scene.effects.runs(effects::kAlphaCutouts) || continuePastCutouts(scene, ray, rh, stopAtNull);
}
// A camera ray's first surface, with the ray counted (and counted invalid when Embree could
// not take it): the bookkeeping any integrator that looks only at the first hit does.
inline bool firstCameraHit(const Scene& scene, const CameraRay& camera, RayCounters& counters, Ray& ray,
                           RayHit& rh) {
  ++counters.camera;
  ray = camera.ray;
  if (!isValidRay(ray)) {
    ++counters.invalid;
    return false;
  }
  return intersectCameraRay(scene, camera, ray, rh);
}

}  // namespace lancer
