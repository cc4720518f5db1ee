// Normal perturbation: Blinn's bump mapping (seed 3.6.3) from a height texture, or a
// tangent-space normal map. Any material takes one:
//   "bump":       {"texture": NAME, "scale": 0.01}   height F = scale * texture scalar
//   "normal_map": {"texture": NAME, "scale": 1}      RGB in [0,1] -> (2c - 1), xy scaled
// Both take "shadowing" (default true): the terminator term of bumpShadowing.
// The shading normal that the material then sees is the perturbed one; see
// docs/textures.md for the derivation, the finite differences and the terminator fixes.
#pragma once
#include <string>

#include "core/textures/texture.h"

namespace lancer {

class Params;
class BuildContext;

struct NormalPerturbation {
  enum class Kind { None, Height, NormalMap };
  Kind kind = Kind::None;
  const Texture* texture = nullptr;
  std::string textureName;
  float scale = 1;
  bool shadowing = true;  // direct light takes the terminator term (core/integrators/shading.h)

  bool enabled() const { return kind != Kind::None; }
  // The perturbed unit normal for the unit outward shading normal n at q. q.dpdu, q.dpdv
  // may be zero (shapes without (u,v)): a frame around n stands in for them.
  Vec3f apply(const TextureQuery& q, const Vec3f& n) const;
};

// Reads "bump" and "normal_map" (at most one of them).
NormalPerturbation readNormalPerturbation(const Params& params, BuildContext& context);

// Blinn's perturbed normal, not normalised: with N = P'_u x P'_v and n the unit outward
// normal (N / |N| up to sign),
//   M = N + D,  D = F'_u (n x P'_v) - F'_v (n x P'_u),
// returned on the outward side (a left-handed parameterisation flips both N and D).
Vec3f blinnPerturbedNormal(const Vec3f& dpdu, const Vec3f& dpdv, const Vec3f& n, float dFdu, float dFdv);

// dF/du and dF/dv of height(q) = scale * texture scalar: the texture's exact derivatives
// when it has them, else central differences over the pixel footprint in (u,v) (or a
// small fixed step without footprint). The shifted lookups move p and objectP along
// dpdu, dpdv too, so solid textures differentiate in 3D.
void heightDerivatives(const Texture& texture, float scale, const TextureQuery& q, float& dFdu, float& dFdv);

}  // namespace lancer
