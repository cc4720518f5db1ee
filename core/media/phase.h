// Phase functions: the angular distribution of light scattered at a point of a medium.
//
//   "phase": {"type": "hg", "g": 0.5}        (default {"type": "hg", "g": 0}: isotropic)
//
// Conventions (those of the path integrator): wo is unit and points back along the ray
// that arrived at the scattering point (towards the camera), wi is unit and points to
// where the path goes next (towards a light). A photon travels along -wi, scatters, and
// leaves along wo, so the scattering angle theta has cos(theta) = dot(-wi, wo)
// = dot(d, wi) with d = -wo the direction the arriving ray travelled. p(wo, wi) is per
// steradian and integrates to 1 over wi; it is symmetric in wo and wi (reciprocity).
//
// Henyey-Greenstein (1941), with mean cosine g in (-1, 1) (g > 0 scatters forwards, g < 0
// backwards, g = 0 is isotropic, 1 / 4 pi):
//
//   p(theta) = (1 - g^2) / (4 pi (1 + g^2 - 2 g cos(theta))^(3/2))
//
// Sampling inverts its CDF in mu = cos(theta) exactly. With phi uniform, the marginal of
// mu is 2 pi p, and
//   P(mu) = int_-1^mu 2 pi p = (1 - g^2) / (2 g) [(1 + g^2 - 2 g mu)^(-1/2) - 1 / (1 + g)];
// setting P(mu) = xi and solving:
//   (1 + g^2 - 2 g mu)^(-1/2) = (1 - g + 2 g xi) / (1 - g^2)
//   mu = (1 + g^2 - ((1 - g^2) / (1 - g + 2 g xi))^2) / (2 g).
// For |g| < 1e-3 the formula cancels catastrophically; there mu = 1 - 2 xi (uniform, the
// limit g -> 0; the density error is below 3|g| < 0.3%). The sample's density is p itself,
// so the weight p / pdf is exactly 1.
#pragma once
#include <memory>
#include <string>

#include "core/math/vec.h"

namespace lancer {

class Params;

struct PhaseSample {
  Vec3f wi;         // unit
  float value = 0;  // p(wo, wi)
  float pdf = 0;    // density of wi in solid angle (equal to value for exact samplers)
};

class PhaseFunction {
 public:
  virtual ~PhaseFunction() = default;
  virtual float eval(const Vec3f& wo, const Vec3f& wi) const = 0;
  virtual float pdf(const Vec3f& wo, const Vec3f& wi) const = 0;
  // u in [0,1)^2. False when no direction could be drawn.
  virtual bool sample(const Vec3f& wo, Vec2f u, PhaseSample& out) const = 0;
  virtual std::string describe() const = 0;  // "hg g=0.5"
};

class HenyeyGreenstein final : public PhaseFunction {
 public:
  explicit HenyeyGreenstein(float g) : g_(g) {}
  float eval(const Vec3f& wo, const Vec3f& wi) const override { return density(-dot(wo, wi)); }
  float pdf(const Vec3f& wo, const Vec3f& wi) const override { return density(-dot(wo, wi)); }
  bool sample(const Vec3f& wo, Vec2f u, PhaseSample& out) const override;
  std::string describe() const override;
  // p as a function of cos(theta), theta the scattering angle.
  float density(float cosTheta) const;
  // The exact inverse of the CDF of cos(theta) at xi in [0, 1).
  float sampleCosTheta(float xi) const;
  float g() const { return g_; }

 private:
  float g_;
};

// Reads params[key] ({"type": "hg", "g": G}); isotropic when the key is absent.
std::unique_ptr<PhaseFunction> readPhaseFunction(const Params& params, const std::string& key);

}  // namespace lancer
