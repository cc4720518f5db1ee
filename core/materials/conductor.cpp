// "conductor": a metal. Its Fresnel reflectance is either the exact one of the complex
// index eta + i k (`eta`, `k`: RGB triples, relative to the outside), or a constant
// `reflectance` (an RGB triple or number, the same at every angle: Mitsuba's conductor with
// material "none" and that specular_reflectance). Without either, reflectance 1.
// `roughness` (default 0) is the GGX alpha (not squared): 0 is an ideal mirror; above 0 a
// single-scattering microfacet BRDF
//   f = F(wo.h) D(h) G1(wo) G1(wi) / (4 cos_i cos_o)      (core/materials/microfacet.h)
// sampled by the visible normals of wo, weight F G1(wi). Keys also: the common name,
// emission, two_sided, transparency.
//
// Under whitted: a mirror is kr = F(cos) per hit (no BRDF); a rough conductor is its BRDF
// for direct light (highlights) and no mirror ray. diffuse() is 0 (no ambient term).
#include <cmath>

#include "core/effects/effects.h"
#include "core/materials/material.h"
#include "core/materials/microfacet.h"
#include "core/math/optics.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/sampling/warps.h"

namespace lancer {

namespace {

class ConductorMaterial final : public Material {
 public:
  ConductorMaterial(const Params& params, BuildContext& context) {
    readSurfaceCommon(params, context);
    bool hasEta = params.has("eta"), hasK = params.has("k"), hasR = params.has("reflectance");
    if ((hasEta || hasK) && hasR)
      params.fail("reflectance", "give either eta and k (exact Fresnel) or reflectance (constant), not both");
    if (hasEta != hasK) params.fail(hasEta ? "eta" : "k", "eta and k go together (the complex index eta + i k)");
    complex_ = hasEta;
    if (complex_) {
      eta_ = params.color("eta");
      k_ = params.color("k");
      for (int i = 0; i < 3; ++i)
        if (eta_[i] <= 0) params.fail("eta", "expected positive numbers");
    } else {
      reflectance_ = params.color("reflectance", Color(1.f));
      for (int i = 0; i < 3; ++i)
        if (reflectance_[i] > 1.0f + 1e-6f) params.fail("reflectance", "expected numbers in [0, 1]");
    }
    float r = float(params.nonNegative("roughness", 0.0));
    smooth_ = r == 0;
    ggx_.alpha = std::max(r, 1e-4f);
  }

  // A smooth conductor is an ideal mirror (its Fresnel weight per hit).
  void declareEffects(EffectsBuilder& b) const override {
    Material::declareEffects(b);
    if (smooth_) b.request("reflection", "a smooth conductor's mirror in", "'" + name + "'");
  }

  Color fresnel(float cosTheta) const { return complex_ ? fresnelConductor(cosTheta, eta_, k_) : reflectance_; }

  Color brdf(const ShadingContext& sc, const Vec3f& wi) const override {
    if (smooth_) return Color(0.f);
    Frame frame(sc.n);
    Vec3f o = frame.toLocal(sc.wo), i = frame.toLocal(wi);
    if (o.z <= 0 || i.z <= 0) return Color(0.f);
    Vec3f h = o + i;
    float len = length(h);
    if (len == 0) return Color(0.f);
    h = h / len;
    float g = ggx_.g1(o, h) * ggx_.g1(i, h);
    if (g == 0) return Color(0.f);
    return fresnel(dot(o, h)) * (ggx_.d(h) * g / (4 * o.z * i.z));
  }
  Color diffuse(const ShadingContext&) const override { return Color(0.f); }
  Color albedo(const ShadingContext&) const override { return fresnel(1.0f); }
  bool hasSmoothLobes(const ShadingContext&) const override { return !smooth_; }

  float pdf(const ShadingContext& sc, const Vec3f& wi) const override {
    if (smooth_ || dot(sc.ng, wi) <= 0) return 0;
    Frame frame(sc.n);
    Vec3f o = frame.toLocal(sc.wo), i = frame.toLocal(wi);
    if (o.z <= 0 || i.z <= 0) return 0;
    Vec3f h = o + i;
    float len = length(h);
    if (len == 0) return 0;
    h = h / len;
    return ggx_.pdfVisible(o, h) / (4 * dot(o, h));
  }

  bool sample(const ShadingContext& sc, float, Vec2f u, BsdfSample& out) const override {
    out.etaScale = 1;
    out.transmission = false;
    if (smooth_) {
      out.wi = reflectDirection(sc.wo, sc.n);
      out.delta = true;
      out.pdf = 1;
      out.weight = fresnel(dot(sc.n, sc.wo));
      return true;
    }
    Frame frame(sc.n);
    Vec3f o = frame.toLocal(sc.wo);
    if (o.z <= 0) return false;
    Vec3f h = ggx_.sampleVisible(o, u);
    float oh = dot(o, h);
    if (oh <= 0) return false;
    Vec3f i = h * (2 * oh) - o;
    if (i.z <= 0) return false;
    out.wi = frame.toWorld(i);
    if (dot(sc.ng, out.wi) <= 0) return false;
    out.delta = false;
    out.pdf = ggx_.pdfVisible(o, h) / (4 * oh);
    if (!(out.pdf > 0)) return false;
    out.weight = fresnel(oh) * ggx_.g1(i, h);
    return !isBlack(out.weight);
  }

  void whittedWeights(const ShadingContext& sc, Color& mirror, Color& transmit) const override {
    mirror = smooth_ ? fresnel(dot(sc.n, sc.wo)) : Color(0.f);
    transmit = Color(0.f);
  }

 private:
  bool complex_ = false, smooth_ = true;
  Color eta_, k_, reflectance_;
  Ggx ggx_{0.1f};
};

}  // namespace

LANCER_REGISTER_TYPE(Material, "conductor", [](const Params& p, BuildContext& c) -> std::unique_ptr<Material> {
  return std::make_unique<ConductorMaterial>(p, c);
});

}  // namespace lancer
