// Medium: a participating medium (fog, smoke, the absorbing inside of a glass), in the
// form that null-collision tracking needs (after pbrt-v4's media; Novak et al. 2014 and
// 2018, Kutz et al. 2017). A medium answers two questions:
//
//   1. "majorant segments along this ray": the ray's extent [0, tMax] (distances along a
//      unit direction, scene units) cut into segments [t0, t1], in increasing order, each
//      with a majorant sigma_maj >= sigma_t(x) = sigma_a(x) + sigma_s(x) for every x in
//      it and channel (RGB), and optionally a control sigma_c <= sigma_t(x) (0 when not
//      known). Outside the segments the medium is empty. A homogeneous medium is one
//      segment with sigma_maj = sigma_c = sigma_t; a grid medium (plugin `volumes`)
//      walks its majorant grid by DDA and hands back one segment per cell it crosses.
//   2. "the coefficients here": sigma_a, sigma_s and the emitted radiance Le at a point.
//
// plus its phase function. That is all the estimators in core/media/tracking.h use:
//
//   delta (null-collision) tracking: tentative collisions are drawn with the rate
//     mu = max_c sigma_maj,c, and each is real (absorption or scattering) or null
//     (sigma_n = mu - sigma_t), so the free-flight distance comes out distributed as
//     sigma_t(t) T(t) with T(t) = exp(-int_0^t sigma_t) without ever integrating sigma_t;
//   ratio tracking (shadow rays): T = E[prod_i (1 - sigma_t(x_i) / mu)] over the tentative
//     collisions x_i;
//   residual ratio tracking: T = exp(-sigma_c (t1 - t0)) E[prod_i (1 - (sigma_t(x_i) -
//     sigma_c) / mu_r)], collisions drawn with mu_r = max_c (sigma_maj - sigma_c): exact
//     (no collision at all) where the control equals sigma_t, as in a homogeneous medium.
//
// Units: sigma per scene unit; Le is radiance, emitted per unit length as sigma_a Le
// (the radiative transfer equation dL/ds = -sigma_t L + sigma_a Le + sigma_s int p L).
//
// The majorant must bound sigma_t: delta tracking clamps sigma_n at 0 (a medium that
// breaks the bound is rendered too thin there), ratio tracking stays unbiased either way.
#pragma once
#include <memory>
#include <string>

#include "core/math/vec.h"
#include "core/media/phase.h"

namespace lancer {

class EffectsBuilder;

struct MediumProperties {
  Color sigmaA, sigmaS;
  Color emission;  // Le (radiance); 0 for media that do not emit
};

struct MajorantSegment {
  float t0 = 0, t1 = 0;  // distances along the unit direction; t1 may be infinite
  Color sigmaMajorant;   // >= sigma_t everywhere in [t0, t1]
  Color sigmaControl;    // <= sigma_t everywhere in [t0, t1] (residual ratio tracking); 0 if unknown
  // Set when the medium is exactly these coefficients all over [t0, t1] (sigma_t =
  // sigmaMajorant = sigmaControl): the estimators then take them instead of calling at(),
  // and transmittance is closed-form. A ray-marched grid hands back one per step.
  const MediumProperties* uniform = nullptr;
};

// Receives the segments of a ray one by one; returning false stops the walk.
class MajorantVisitor {
 public:
  virtual bool visit(const MajorantSegment& segment) = 0;

 protected:
  ~MajorantVisitor() = default;
};

class Medium {
 public:
  virtual ~Medium() = default;
  // The segments of origin + t direction (direction unit), 0 <= t <= tMax (tMax may be
  // infinite), in increasing t, clipped to [0, tMax], until visitor.visit returns false.
  virtual void majorants(const Vec3f& origin, const Vec3f& direction, float tMax,
                         MajorantVisitor& visitor) const = 0;
  virtual MediumProperties at(const Vec3f& p) const = 0;
  virtual const PhaseFunction& phase() const = 0;
  // false when sigma_s is 0 everywhere: the path then multiplies in the transmittance
  // (residual ratio tracking) instead of sampling collisions that could only absorb.
  virtual bool scatters() const { return true; }
  // true when Le is non-zero somewhere: the path adds sigma_a Le at its collisions.
  virtual bool emits() const { return false; }
  virtual std::string describe() const = 0;  // "homogeneous (sigma_t 4, albedo 0.8, hg g=0)"
  // The effects this medium calls for where the scene uses it (`where`: "inside
  // objects[2]", "around the camera"). Default: "media", which the integrators that
  // track media handle. A grid medium that needs a majorant pass requires it at build time.
  virtual void declareEffects(EffectsBuilder& b, const std::string& where) const;

  std::string name;  // the key of the scene's "media" table
};

// Walks the segments with a lambda: bool(const MajorantSegment&).
template <typename F>
void forEachMajorant(const Medium& medium, const Vec3f& origin, const Vec3f& direction, float tMax, F&& f) {
  struct Adapter final : MajorantVisitor {
    F& f;
    explicit Adapter(F& fn) : f(fn) {}
    bool visit(const MajorantSegment& s) override { return f(s); }
  } adapter(f);
  medium.majorants(origin, direction, tMax, adapter);
}

}  // namespace lancer
