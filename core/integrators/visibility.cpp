#include "core/integrators/visibility.h"

#include <cstring>

#include "core/math/float_error.h"
#include "core/sampling/sample_stream.h"

namespace lancer {

namespace {

// A ray crosses at most this many cut-out points before it is taken as blocked.
constexpr int kMaxCutouts = 256;

uint32_t floatBits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

}  // namespace

void fillPointQuery(const SceneObject& object, const SurfaceHit& hit, const Vec3f& n, TextureQuery& q) {
  q.p = hit.p;
  q.objectP = hit.objectP;
  q.uv = hit.uv;
  q.n = n;
  q.objectN = n;
  q.dpdu = hit.dpdu;
  q.dpdv = hit.dpdv;
  q.shape = object.shape.get();
  q.primId = hit.primId;
  if (object.hasTransform) {
    q.toObject = &object.vectorToObject;
    Vec3f on = object.normalToObject(n);
    if (lengthSquared(on) > 0) q.objectN = normalize(on);
  }
}

TextureQuery pointQuery(const SceneObject& object, const SurfaceHit& hit) {
  TextureQuery q;
  fillPointQuery(object, hit, object.shading == ShadingMode::Flat ? hit.ng : hit.ns, q);
  return q;
}

bool cutsOut(const SceneObject& object, const SurfaceHit& hit) {
  const Opacity& alpha = object.material->alpha;
  if (!alpha.enabled()) return false;
  float a = alpha.at(pointQuery(object, hit));
  if (a >= 1) return false;
  if (a <= 0) return true;
  uint64_t key = (uint64_t(object.geomId) << 32) ^ hit.primId;
  key = mix64(key ^ (uint64_t(floatBits(hit.objectP.x)) << 32 | floatBits(hit.objectP.y)));
  key = mix64(key ^ floatBits(hit.objectP.z) ^ (uint64_t(floatBits(hit.uv.x)) << 32 | floatBits(hit.uv.y)));
  float u = float(key >> 40) * (1.0f / float(1 << 24));
  return u >= a;
}

// rh holds the closest hit along ray; skips the cut-out ones.
bool continuePastCutouts(const Scene& scene, Ray& ray, RayHit& rh, bool stopAtNull) {
  for (int crossed = 0; crossed < kMaxCutouts; ++crossed) {
    const SceneObject& object = scene.objectOf(rh);
    if (!object.material->alpha.enabled() || (stopAtNull && object.material->nullSurface)) return true;
    SurfaceHit hit = object.shape->surfaceHit(ray, rh);
    if (!cutsOut(object, hit)) return true;
    // Continue from just past the hole, towards the same end.
    Vec3f d = ray.direction;
    float lengthD = length(d);
    Vec3f origin = offsetRayOrigin(hit.p, hit.pError, hit.ng, d);
    float travelled = dot(origin - ray.origin, d) / (lengthD * lengthD);
    ray.origin = origin;
    ray.tMin = 0;
    ray.tMax = ray.tMax - travelled;
    if (!(ray.tMax > 0)) return false;
    if (!scene.accelerator->intersect(ray, rh)) return false;
  }
  return true;  // too many holes: taken as a surface
}

}  // namespace lancer
