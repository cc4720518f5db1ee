#include "core/integrators/shading.h"

#include <algorithm>
#include <cmath>

#include "core/integrators/visibility.h"
#include "core/math/optics.h"

namespace lancer {

namespace {

// Footprint derivatives beyond this are grazing-angle artefacts: clamped.
constexpr float kMaxUvDerivative = 1e8f;

float clampDerivative(float v) {
  return std::isfinite(v) ? std::clamp(v, -kMaxUvDerivative, kMaxUvDerivative) : 0.0f;
}

}  // namespace

void computeFootprint(const SurfaceHit& hit, const RayDifferential& differential, TextureQuery& q) {
  if (!differential.valid) return;
  // The neighbouring rays meet the tangent plane n.x = n.p at p + dpdx and p + dpdy.
  const Vec3f& n = hit.ng;
  float d = dot(n, hit.p);
  float denomX = dot(n, differential.xDirection), denomY = dot(n, differential.yDirection);
  if (denomX == 0 || denomY == 0) return;
  float tx = (d - dot(n, differential.xOrigin)) / denomX;
  float ty = (d - dot(n, differential.yOrigin)) / denomY;
  if (!std::isfinite(tx) || !std::isfinite(ty)) return;
  q.dpdx = differential.xOrigin + differential.xDirection * tx - hit.p;
  q.dpdy = differential.yOrigin + differential.yDirection * ty - hit.p;
  // (du, dv) from dp = dpdu du + dpdv dv by least squares (the normal equations of the
  // 3x2 system; dp lies in the tangent plane up to rounding).
  float a00 = dot(hit.dpdu, hit.dpdu), a01 = dot(hit.dpdu, hit.dpdv), a11 = dot(hit.dpdv, hit.dpdv);
  float det = a00 * a11 - a01 * a01;
  if (!(det > 0) || !std::isfinite(det)) return;
  float inv = 1 / det;
  auto solve = [&](const Vec3f& dp, float& du, float& dv) {
    float b0 = dot(hit.dpdu, dp), b1 = dot(hit.dpdv, dp);
    du = clampDerivative((a11 * b0 - a01 * b1) * inv);
    dv = clampDerivative((a00 * b1 - a01 * b0) * inv);
  };
  solve(q.dpdx, q.dudx, q.dvdx);
  solve(q.dpdy, q.dudy, q.dvdy);
}

void shadeTextured(const Scene& scene, const RayDifferential& differential, const RayHit& rh,
                   const Vec3f& outward, ShadedHit& s) {
  const SceneObject& object = *s.object;
  const Material& m = *object.material;
  const Effects& effects = scene.effects;
  SurfaceHit& hit = s.hit;
  ShadingContext& sc = s.sc;
  // Footprints and bump read the tangents; only then do meshes compute them.
  if (effects.runs(effects::kRayDifferentials)) object.shape->addDerivatives(rh, hit);

  TextureQuery& q = sc.texture;
  if (effects.runs(effects::kTextures))
    fillPointQuery(object, hit, outward, q);
  else
    q.n = outward;
  if (effects.runs(effects::kRayDifferentials)) {
    computeFootprint(hit, differential, q);
    // Flat-shaded meshes have a constant normal per face; flat analytic shapes shade
    // with ng, whose derivatives dn/du, dn/dv are.
    if (object.shading != ShadingMode::Flat || !object.shape->triangleMesh()) {
      float sign = dot(outward, sc.ng) < 0 ? -1.0f : 1.0f;
      s.dndx = (hit.dndu * q.dudx + hit.dndv * q.dvdx) * sign;
      s.dndy = (hit.dndu * q.dudy + hit.dndv * q.dvdy) * sign;
    }
  }

  Vec3f ns = outward;
  bool bumped = effects.runs(effects::kBump) && m.normalPerturbation.enabled();
  if (bumped) ns = m.normalPerturbation.apply(q, outward);
  ns = faceForward(ns, sc.ng);
  if (bumped) ns = keepReflectionAbove(ns, sc.ng, sc.wo);
  sc.n = ns;
  sc.bumped = bumped;
  sc.terminatorShadowing = bumped && m.normalPerturbation.shadowing;
}

Vec3f keepReflectionAbove(const Vec3f& ns, const Vec3f& ng, const Vec3f& wo) {
  // The mirror direction must leave at least this far above the surface (a fraction of
  // wo's own elevation, so that grazing views are not bent more than they need).
  float cosWo = dot(ng, wo);
  float threshold = std::min(0.9f * cosWo, 0.01f);
  auto reflectionElevation = [&](const Vec3f& n) { return dot(ng, n * (2 * dot(wo, n)) - wo); };
  if (reflectionElevation(ns) >= threshold) return ns;
  // Bisection on the blend towards ng, whose mirror direction has elevation cosWo.
  float lo = 0, hi = 1;
  for (int i = 0; i < 16; ++i) {
    float mid = 0.5f * (lo + hi);
    if (reflectionElevation(normalize(ns * (1 - mid) + ng * mid)) >= threshold)
      hi = mid;
    else
      lo = mid;
  }
  return normalize(ns * (1 - hi) + ng * hi);
}

float bumpShadowing(const ShadingContext& sc, const Vec3f& wi) {
  if (!sc.terminatorShadowing) return 1;
  float cosG = dot(sc.ng, wi), cosS = dot(sc.n, wi), cosGS = dot(sc.ng, sc.n);
  if (cosG <= 0 || cosS <= 0 || cosGS <= 0) return cosG > 0 && cosS > 0 ? 1.0f : 0.0f;
  float g = std::min(1.0f, cosG / (cosS * cosGS));
  return -g * g * g + g * g + g;
}

namespace {

// The differential of a bounce at s: origins moved by the footprint, directions from
// `direction(neighbour's incoming direction, dn/dx or dn/dy)`.
template <typename Direction>
RayDifferential bounced(const ShadedHit& s, const RayDifferential& in, Direction direction) {
  RayDifferential out;
  const TextureQuery& q = s.sc.texture;
  out.xOrigin = s.hit.p + q.dpdx;
  out.yOrigin = s.hit.p + q.dpdy;
  out.xDirection = direction(in.xDirection, s.dndx);
  out.yDirection = direction(in.yDirection, s.dndy);
  out.valid = isFinite(out.xDirection) && isFinite(out.yDirection);
  return out;
}

}  // namespace

RayDifferential reflectDifferential(const ShadedHit& s, const RayDifferential& in, const Vec3f& wi) {
  if (!in.valid || !s.sc.texture.hasFootprint()) return RayDifferential();
  const Vec3f& n = s.sc.n;
  const Vec3f& wo = s.sc.wo;
  // wi = 2 (wo.n) n - wo, differentiated along the footprint.
  return bounced(s, in, [&](const Vec3f& neighbourDir, const Vec3f& dndx) {
    Vec3f dwo = -neighbourDir - wo;
    float dcos = dot(dwo, n) + dot(wo, dndx);
    return normalize(wi - dwo + (dndx * dot(wo, n) + n * dcos) * 2.0f);
  });
}

RayDifferential refractDifferential(const ShadedHit& s, const RayDifferential& in, const Vec3f& wi,
                                    float eta) {
  if (!in.valid || !s.sc.texture.hasFootprint()) return RayDifferential();
  const Vec3f& n = s.sc.n;
  const Vec3f& wo = s.sc.wo;
  // wi = -eta wo + mu n with mu = eta cos_i - cos_t, cos_i = wo.n, cos_t = |wi.n|, and
  // cos_t^2 = 1 - eta^2 (1 - cos_i^2), so d mu = (eta - eta^2 cos_i / cos_t) d cos_i.
  float cosI = dot(wo, n), cosT = std::abs(dot(wi, n));
  if (!(cosT > 0)) return RayDifferential();
  float mu = eta * cosI - cosT;
  return bounced(s, in, [&](const Vec3f& neighbourDir, const Vec3f& dndx) {
    Vec3f dwo = -neighbourDir - wo;
    float dcos = dot(dwo, n) + dot(wo, dndx);
    float dmu = (eta - eta * eta * cosI / cosT) * dcos;
    return normalize(wi - dwo * eta + dndx * mu + n * dmu);
  });
}

}  // namespace lancer
