// "cook_torrance": the seed's 3.2.2.2 with Cook & Torrance (1982):
//   f = kd / pi + D F G / (4 (N.L) (N.O))
//   D = exp(-tan^2(alpha) / m^2) / (pi m^2 cos^4(alpha))   normalised Beckmann, m = roughness,
//                                                          alpha the angle between N and H
//   F = Schlick's F0 + (1 - F0)(1 - O.H)^5 with F0 = ks, or the exact dielectric Fresnel
//       term at O.H when ior is given instead of ks
//   G = min(1, 2 (N.H)(N.O) / (O.H), 2 (N.H)(N.L) / (O.H))  (Torrance-Sparrow V-cavities)
// Keys: kd, ks (or ior), roughness, and the common kr, kt, emission, two_sided, transparency.
//
// Under path: lobes diffuse (cosine sampled), specular (the half vector drawn from
// D(h) cos(theta_h), the exact Beckmann sampler), kr mirror and kt transmission, chosen in
// proportion to kd, the specular weight (the mean of F0, at least a quarter of the smooth
// lobes' share when kd > 0, so that highlights are not starved), kr and kt.
#include <algorithm>
#include <cmath>

#include "core/materials/material.h"
#include "core/math/optics.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/sampling/warps.h"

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
    roughness_ = readScalarInput(params, "roughness", 0.3, true, context);
  }

  Color brdf(const ShadingContext& sc, const Vec3f& wi) const override {
    Color f = kd_.eval(sc.texture) * kInvPi;
    float nl = dot(sc.n, wi), no = dot(sc.n, sc.wo);
    if (nl <= 0 || no <= 0) return f;
    Vec3f h = normalize(wi + sc.wo);
    float nh = dot(sc.n, h), oh = dot(sc.wo, h);
    if (nh <= 0 || oh <= 0) return f;
    float m = roughness(sc), m2 = m * m;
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
  bool usesTextures() const override {
    return Material::usesTextures() || kd_.texture || ks_.texture || roughness_.texture;
  }

  float pdf(const ShadingContext& sc, const Vec3f& wi) const override { return smoothPdf(sc, wi, lobes(sc)); }

  bool sample(const ShadingContext& sc, float uLobe, Vec2f u, BsdfSample& out) const override {
    Lobes l = lobes(sc);
    if (l.total <= 0) return false;
    float x = uLobe * l.total;
    if (x < l.w[0] + l.w[1]) {
      Vec3f wi;
      if (x < l.w[0]) {
        wi = Frame(sc.n).toWorld(squareToCosineHemisphere(u));
      } else {
        // Beckmann: tan^2(theta_h) = -m^2 log(1 - u), density D(h) cos(theta_h).
        float m = roughness(sc);
        float tan2 = -m * m * std::log(1 - u.x);
        float cosH = 1 / std::sqrt(1 + tan2), sinH = std::sqrt(std::max(0.0f, 1 - cosH * cosH));
        float phi = 2 * kPi * u.y;
        Vec3f h = Frame(sc.n).toWorld({sinH * std::cos(phi), sinH * std::sin(phi), cosH});
        if (dot(sc.wo, h) <= 0) return false;
        wi = reflectDirection(sc.wo, h);
      }
      return finishSmoothSample(sc, wi, smoothPdf(sc, wi, l), out);
    }
    int which = x < l.w[0] + l.w[1] + l.w[2] ? 0 : 1;
    sampleIdealLobe(sc, which, which == 0 ? l.kr : l.kt, l.w[2 + which] / l.total, out);
    return true;
  }

 private:
  struct Lobes {
    float w[4] = {0, 0, 0, 0};  // diffuse, specular, mirror, transmission
    float total = 0;
    Color kr, kt;
  };
  Lobes lobes(const ShadingContext& sc) const {
    Lobes l;
    l.w[0] = channelMean(kd_.eval(sc.texture));
    float f0 = exactFresnel_ ? fresnelDielectric(1.0f, ior) : channelMean(ks_.eval(sc.texture));
    // At least 1/4 of the smooth lobes' share; never 0 (Schlick is > 0 at grazing even for F0 = 0).
    l.w[1] = std::max({f0, l.w[0] / 3, 0.01f});
    l.kr = kr.eval(sc.texture);
    l.kt = kt.eval(sc.texture);
    l.w[2] = channelMean(l.kr);
    l.w[3] = channelMean(l.kt);
    l.total = l.w[0] + l.w[1] + l.w[2] + l.w[3];
    return l;
  }
  float smoothPdf(const ShadingContext& sc, const Vec3f& wi, const Lobes& l) const {
    if (l.total <= 0 || dot(sc.ng, wi) <= 0 || dot(sc.n, wi) <= 0) return 0;
    float p = 0;
    if (l.w[0] > 0) p += l.w[0] * cosineHemispherePdf(dot(sc.n, wi));
    if (l.w[1] > 0) {
      Vec3f h = wi + sc.wo;
      float len = length(h);
      if (len > 0) {
        h = h / len;
        float nh = dot(sc.n, h), oh = dot(sc.wo, h);
        if (nh > 0 && oh > 0) {
          float m = roughness(sc), m2 = m * m, cos2 = nh * nh;
          float d = std::exp(-(1 - cos2) / cos2 / m2) / (kPi * m2 * cos2 * cos2);
          p += l.w[1] * d * nh / (4 * oh);
        }
      }
    }
    return p / l.total;
  }

  // A textured roughness is kept above 1e-3: the Beckmann D has no limit at 0.
  float roughness(const ShadingContext& sc) const { return std::max(1e-3f, roughness_.eval(sc.texture)); }

  ColorInput kd_, ks_;
  ScalarInput roughness_;
  bool exactFresnel_ = false;
};

}  // namespace

LANCER_REGISTER_TYPE(Material, "cook_torrance",
                     [](const Params& p, BuildContext& c) -> std::unique_ptr<Material> {
                       return std::make_unique<CookTorranceMaterial>(p, c);
                     });

}  // namespace lancer
