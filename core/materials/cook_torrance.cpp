// "cook_torrance": the seed's 3.2.2.2 with Cook & Torrance (1982):
//   f = kd / pi + D F G / (4 (N.L) (N.O))
//   D = exp(-tan^2(alpha) / m^2) / (pi m^2 cos^4(alpha))   normalised Beckmann, m = roughness,
//                                                          alpha the angle between N and H
//   F = Schlick's F0 + (1 - F0)(1 - O.H)^5 with F0 = ks, or the exact dielectric Fresnel
//       term at O.H when ior is given instead of ks
//   G = min(1, 2 (N.H)(N.O) / (O.H), 2 (N.H)(N.L) / (O.H))  (Torrance-Sparrow V-cavities)
// Keys: kd, ks (or ior), roughness, and the common kr, kt, emission, two_sided, transparency.
#include <cmath>

#include "core/materials/material.h"
#include "core/plugin/registry.h"
#include "core/scene/build_context.h"

namespace lancer {

namespace {

class CookTorranceMaterial final : public Material {
 public:
  CookTorranceMaterial(const Params& params, BuildContext& context) {
    bool hasIor = params.has("ior");
    readCommon(params, context);
    kd_ = readColorInput(params, "kd", Color(0.f), context);
    if (params.has("ks") && hasIor && kt.isZero())
      params.fail("ior", "give either ks (Schlick's F0) or ior (exact Fresnel), not both");
    exactFresnel_ = hasIor && !params.has("ks");
    ks_ = readColorInput(params, "ks", Color(0.04f), context);
    roughness_ = float(params.positive("roughness", 0.3));
  }

  Color brdf(const ShadingContext& sc, const Vec3f& wi) const override {
    Color f = kd_.eval(sc.texture) * kInvPi;
    float nl = dot(sc.n, wi), no = dot(sc.n, sc.wo);
    if (nl <= 0 || no <= 0) return f;
    Vec3f h = normalize(wi + sc.wo);
    float nh = dot(sc.n, h), oh = dot(sc.wo, h);
    if (nh <= 0 || oh <= 0) return f;
    float m2 = roughness_ * roughness_;
    float cos2 = nh * nh;
    float tan2 = (1 - cos2) / cos2;
    float d = std::exp(-tan2 / m2) / (kPi * m2 * cos2 * cos2);
    float g = std::min(1.0f, std::min(2 * nh * no / oh, 2 * nh * nl / oh));
    Color fresnel;
    if (exactFresnel_) {
      fresnel = Color(fresnelDielectric(oh, ior));
    } else {
      Color f0 = ks_.eval(sc.texture);
      float w = std::pow(1 - oh, 5.0f);
      fresnel = f0 + (Color(1.f) - f0) * w;
    }
    return f + fresnel * (d * g / (4 * nl * no));
  }

  Color diffuse(const ShadingContext& sc) const override { return kd_.eval(sc.texture); }
  bool usesTextures() const override { return Material::usesTextures() || kd_.texture || ks_.texture; }

 private:
  ColorInput kd_, ks_;
  float roughness_ = 0.3f;
  bool exactFresnel_ = false;
};

}  // namespace

LANCER_REGISTER_TYPE(Material, "cook_torrance",
                     [](const Params& p, BuildContext& c) -> std::unique_ptr<Material> {
                       return std::make_unique<CookTorranceMaterial>(p, c);
                     });

}  // namespace lancer
