// Materials: the BRDF of a surface, the same function under every integrator, plus
// the keys every material shares (kr, kt, ior, emission, two_sided, transparency).
//
// Two views of one material:
//   - whitted: brdf() for direct light, and the ideal mirror and transmission weights of
//     whittedWeights() (kr, kt of the scene by default) for its recursion;
//   - path: the full scattering function as lobes that can be sampled (sample()), and its
//     non-delta part evaluated (eval(), pdf()) for light sampling and MIS. brdf() is the
//     non-delta reflection part in both views, so both integrators see the same BRDF.
// See docs/path_tracing.md for how each material maps to each integrator.
#pragma once
#include <algorithm>
#include <cmath>
#include <string>

#include "core/materials/bump.h"
#include "core/textures/texture.h"

namespace lancer {

class Params;
class BuildContext;
class EffectsBuilder;

// The local frame at a shading point. n and ng are unit and face the outgoing direction wo.
struct ShadingContext {
  Vec3f p, n, ng, wo;
  TextureQuery texture;
  // Whether wo is on the side of the shape's outward (geometric) normal: a ray entering a
  // transmissive object sees frontFace true. Interfaces with an ior need it.
  bool frontFace = true;
  // n was perturbed by bump or normal mapping; terminatorShadowing: direct light then
  // takes the term that hides the perturbed normal's terminator (bumpShadowing).
  bool bumped = false;
  bool terminatorShadowing = false;
};

// One direction drawn from a material's scattering function (path integrator).
struct BsdfSample {
  Vec3f wi;          // unit, world space, away from the surface
  Color weight;      // f |cos(theta_i)| / pdf; for delta lobes, the lobe's weight / its probability
  float pdf = 0;     // density in solid angle of the non-delta part; for delta lobes the lobe's probability
  bool delta = false;         // an ideal mirror or refraction: no light sampling competes with it (no MIS)
  bool transmission = false;  // wi leaves on the other side of the surface
  float etaScale = 1;         // the factor (n_t / n_i)^2 by which weight was divided for radiance; RR undoes it
};

// The seed's transparency: a constant t, or for curved surfaces (Kay and Greenberg)
// t = t_min + (t_max - t_min) (1 - (1 - n_z)^m) with n_z = |N . d|, so that a thin
// shell is more opaque towards its silhouette, or a texture's scalar (clamped to [0,1]).
struct Transparency {
  enum class Kind { None, Constant, Curved, Textured };
  Kind kind = Kind::None;
  float t = 0, tMin = 0, tMax = 0, m = 1;
  const Texture* texture = nullptr;

  float at(float nz, const TextureQuery& q) const {
    switch (kind) {
      case Kind::None: return 0;
      case Kind::Constant: return t;
      case Kind::Curved: return tMin + (tMax - tMin) * (1 - std::pow(1 - std::min(1.0f, std::abs(nz)), m));
      case Kind::Textured: return std::clamp(texture->evaluateScalar(q), 0.0f, 1.0f);
    }
    return 0;
  }
  bool enabled() const { return kind != Kind::None && !(kind == Kind::Constant && t == 0); }
};

// Opacity for cut-outs (`alpha`): where it is 0 the surface is not there, for camera,
// secondary and shadow rays alike; between 0 and 1 a surface point is kept with that
// probability (see cutsOut in core/integrators/visibility.h). A constant or a texture.
struct Opacity {
  ScalarInput input{1.0f};  // a texture is read through evaluateAlpha, not evaluateScalar

  bool enabled() const { return input.texture || input.value < 1; }
  float at(const TextureQuery& q) const {
    return input.texture ? std::clamp(input.texture->evaluateAlpha(q), 0.0f, 1.0f) : input.value;
  }
};

class Material {
 public:
  virtual ~Material() = default;
  // f(wo, wi) for wi on the side of n (reflection only; transmission is kt's ideal lobe).
  virtual Color brdf(const ShadingContext& sc, const Vec3f& wi) const = 0;
  // The diffuse reflectance kd: the ambient term's factor and the albedo AOV. It depends on
  // the point only through textures (sc.texture): without them it is one colour, which
  // the aov integrator looks up once per object.
  virtual Color diffuse(const ShadingContext& sc) const = 0;
  virtual bool usesTextures() const;
  // The effects this material calls for when an object uses it (kr: reflection, kt:
  // refraction, transparency, textures, emission, bump, alpha). Materials with lobes of
  // their own (dielectric, conductor) add theirs.
  virtual void declareEffects(EffectsBuilder& b) const;

  // --- The path integrator's view (defaults: the BRDF sampled by the cosine) ---
  // The non-delta part of the BSDF, any wi (reflection and transmission; no cosine).
  // Default: brdf() when wi lies above both the shading and the geometric normal, else 0.
  virtual Color eval(const ShadingContext& sc, const Vec3f& wi) const;
  // The density in solid angle with which sample() returns wi (its non-delta part),
  // including the probability of choosing the lobes that produce it.
  virtual float pdf(const ShadingContext& sc, const Vec3f& wi) const;
  // Draws wi; uLobe picks a lobe, u the direction within it. False: the path is absorbed
  // (no lobe, or a direction below the geometric surface).
  virtual bool sample(const ShadingContext& sc, float uLobe, Vec2f u, BsdfSample& out) const;
  // False when the material has only delta lobes here: light sampling would find nothing.
  virtual bool hasSmoothLobes(const ShadingContext&) const { return true; }
  // The albedo AOV under path (denoisers): diffuse() by default; 1 for glass, the
  // normal-incidence Fresnel for metals.
  virtual Color albedo(const ShadingContext& sc) const { return diffuse(sc); }
  // --- The whitted integrator's view ---
  // The mirror and transmission weights at this hit. Default: the kr and kt keys.
  // dielectric: Fresnel F and 1 - F per hit; conductor: its Fresnel (smooth only).
  virtual void whittedWeights(const ShadingContext& sc, Color& mirror, Color& transmit) const;

  ColorInput kr, kt;
  float ior = 1.5f;
  Color emission;
  bool twoSided = false;
  Transparency transparency;
  Opacity alpha;
  NormalPerturbation normalPerturbation;  // bump or normal_map
  std::string name;
  // The built-in "null" material (NullMaterial): not a surface but a medium boundary.
  bool nullSurface = false;
  // A fibre's scattering (hair): defined over the whole sphere of wi around a curve, not
  // over the hemisphere of a normal. brdf() and eval() then hold their own projection
  // factor divided by |n . wi|, so that the integrators' f |n . wi| is the fibre's
  // scattering, and whitted lights it from every side (no hemisphere test).
  bool fiber = false;

 protected:
  // Reads the shared keys; subclasses call it from their constructor.
  void readCommon(const Params& params, BuildContext& context);
  // The physically based materials (diffuse, dielectric, conductor) read only these:
  // name, emission, two_sided, transparency, alpha, bump / normal_map (no kr, kt).
  void readSurfaceCommon(const Params& params, BuildContext& context);
  // The ideal lobes of the kr and kt keys under path (phong, cook_torrance): a mirror of
  // weight kr, and a refraction through ior of weight kt (no Fresnel; under total
  // internal reflection the kt lobe mirrors, as whitted does). `which` 0 = kr, 1 = kt.
  void sampleIdealLobe(const ShadingContext& sc, int which, const Color& weight, float probability,
                       BsdfSample& out) const;
  // Fills out for a direction wi drawn from the smooth (non-delta) lobes with density pdf:
  // weight = brdf * cos / pdf. False when wi is below the shading or geometric surface or
  // pdf is zero.
  bool finishSmoothSample(const ShadingContext& sc, const Vec3f& wi, float pdf, BsdfSample& out) const;
};

// Emits `radiance` and reflects nothing: the visible surface of an `area` light.
class EmitterMaterial final : public Material {
 public:
  EmitterMaterial(const Color& radiance, bool twoSidedEmission) {
    emission = radiance;
    twoSided = twoSidedEmission;
  }
  Color brdf(const ShadingContext&, const Vec3f&) const override { return Color(0.f); }
  Color diffuse(const ShadingContext&) const override { return Color(0.f); }
  Color eval(const ShadingContext&, const Vec3f&) const override { return Color(0.f); }
  float pdf(const ShadingContext&, const Vec3f&) const override { return 0; }
  bool sample(const ShadingContext&, float, Vec2f, BsdfSample&) const override { return false; }
  bool hasSmoothLobes(const ShadingContext&) const override { return false; }
};

// "material": "null", built in: a surface that does nothing, the boundary of a medium
// that rays cross without scattering or refraction (an index-matched interface). Its
// alpha is 0, so every ray that does not track media passes it as a cut-out (whitted,
// aov, and path in scenes without media: media count as vacuum there); path with media
// stops at it (intersectSurfaceOrBoundary) to change the ray's medium.
class NullMaterial final : public Material {
 public:
  NullMaterial() {
    name = "null";
    nullSurface = true;
    alpha.input.value = 0;
  }
  Color brdf(const ShadingContext&, const Vec3f&) const override { return Color(0.f); }
  Color diffuse(const ShadingContext&) const override { return Color(0.f); }
  Color eval(const ShadingContext&, const Vec3f&) const override { return Color(0.f); }
  float pdf(const ShadingContext&, const Vec3f&) const override { return 0; }
  bool sample(const ShadingContext&, float, Vec2f, BsdfSample&) const override { return false; }
  bool hasSmoothLobes(const ShadingContext&) const override { return false; }
};

// Fresnel reflectance of a dielectric interface for unpolarised light; eta = n_t / n_i.
float fresnelDielectric(float cosThetaI, float eta);
// Fresnel reflectance of a conductor (complex index eta + i k relative to the outside) for
// unpolarised light, per channel; cosThetaI in [0, 1].
Color fresnelConductor(float cosThetaI, const Color& eta, const Color& k);
// The mean of the three channels: the weight by which path picks lobes.
inline float channelMean(const Color& c) { return (c.x + c.y + c.z) * (1.0f / 3.0f); }

}  // namespace lancer
