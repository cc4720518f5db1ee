// "dielectric": a smooth interface between the outside (index `ext_ior`, default 1) and
// the inside (index `ior`, default 1.5) of a closed object, with the exact Fresnel
// reflectance F for unpolarised light and total internal reflection. No roughness.
// Keys: ior, ext_ior, and the common name, emission, two_sided, transparency.
//
//   {"type": "dielectric", "ior": 1.5}                      glass in air
//   {"type": "dielectric", "ior": 1.5, "ext_ior": 1.333}    glass in water
//
// Only the relative index eta = ior / ext_ior enters Fresnel and Snell, so it is what the
// material keeps (Material::ior). ior = ext_ior is an index-matched interface: F = 0 and
// the ray goes straight on (exactly, without rounding), as through "material": "null".
// Absorption inside is a medium: {"interior": "ink"} on the object (docs/path_tracing.md):
// under path the refracted ray enters the interior medium and the reflected one stays
// where it was; whitted ignores media.
//
// Under path: reflect with probability F, refract with probability 1 - F (Snell), each a
// delta lobe of weight 1; a refracted ray's radiance is divided by (n_t / n_i)^2, the
// compression of solid angle across the interface (as Mitsuba in radiance mode), which
// cancels for a path that enters and leaves a closed object.
// Under whitted: no BRDF (black to direct light, no ambient), and the recursion weights
// kr = F, kt = 1 - F evaluated at each hit; under total internal reflection F = 1.
#include <cmath>

#include "core/effects/effects.h"
#include "core/materials/material.h"
#include "core/math/optics.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"

namespace lancer {

namespace {

class DielectricMaterial final : public Material {
 public:
  DielectricMaterial(const Params& params, BuildContext& context) {
    readSurfaceCommon(params, context);
    ior = float(params.positive("ior", 1.5) / params.positive("ext_ior", 1.0));
  }

  // Every hit reflects (F) and refracts (1 - F, or total internal reflection).
  void declareEffects(EffectsBuilder& b) const override {
    Material::declareEffects(b);
    std::string label = "'" + name + "'";
    b.request("reflection", "Fresnel reflection in", label);
    b.request("refraction", "Fresnel refraction in", label);
  }

  Color brdf(const ShadingContext&, const Vec3f&) const override { return Color(0.f); }
  Color diffuse(const ShadingContext&) const override { return Color(0.f); }
  Color albedo(const ShadingContext&) const override { return Color(1.f); }
  Color eval(const ShadingContext&, const Vec3f&) const override { return Color(0.f); }
  float pdf(const ShadingContext&, const Vec3f&) const override { return 0; }
  bool hasSmoothLobes(const ShadingContext&) const override { return false; }

  bool sample(const ShadingContext& sc, float uLobe, Vec2f, BsdfSample& out) const override {
    float cosI = dot(sc.n, sc.wo);
    float eta = sc.frontFace ? ior : 1 / ior;  // n_t / n_i
    out.delta = true;
    out.weight = Color(1.f);
    out.etaScale = 1;
    out.transmission = false;
    if (ior == 1) {  // index-matched: straight through
      out.wi = -sc.wo;
      out.pdf = 1;
      out.transmission = true;
      return true;
    }
    float f = fresnelDielectric(cosI, eta);
    Vec3f wt;
    if (uLobe >= f && refractDirection(sc.wo, sc.n, 1 / eta, wt)) {
      out.wi = wt;
      out.pdf = 1 - f;
      out.transmission = true;
      out.weight = Color(1 / (eta * eta));
      out.etaScale = eta * eta;
      return true;
    }
    out.wi = reflectDirection(sc.wo, sc.n);
    out.pdf = f;
    return true;
  }

  void whittedWeights(const ShadingContext& sc, Color& mirror, Color& transmit) const override {
    float f = ior == 1 ? 0.0f : fresnelDielectric(dot(sc.n, sc.wo), sc.frontFace ? ior : 1 / ior);
    mirror = Color(f);
    transmit = Color(1 - f);
  }
};

}  // namespace

LANCER_REGISTER_TYPE(Material, "dielectric", [](const Params& p, BuildContext& c) -> std::unique_ptr<Material> {
  return std::make_unique<DielectricMaterial>(p, c);
});

}  // namespace lancer
