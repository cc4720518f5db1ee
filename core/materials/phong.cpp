// "phong": the seed's Phong model (3.2.2.1), energy-normalised so that the same BRDF
// serves the Whitted and the path integrator:
//   f = kd / pi + ks (n + 2) / (2 pi) cos^n(alpha),  alpha between R (wi mirrored about N) and O,
// or with highlight "blinn":
//   f = kd / pi + ks (n + 8) / (8 pi) cos^n(alpha),  alpha between N and H = (wi + wo) / |wi + wo|.
// Keys: kd, ks (colours or textures), shininess n, highlight ("phong" | "blinn"), and the
// common kr, kt, ior, emission, two_sided, transparency. kd + ks + kr + kt may not exceed 1.
//
// Under path the four lobes (diffuse, glossy, kr mirror, kt transmission) are chosen in
// proportion to the means of their weights, without Fresnel. The diffuse lobe is sampled
// by the cosine, the glossy one exactly (cos^n about the mirror direction for "phong", the
// half vector by cos^n about N for "blinn"); a smooth sample's weight is the whole
// f cos / (mixture pdf) (one-sample MIS between the two smooth lobes).
#include <cmath>

#include "core/materials/material.h"
#include "core/math/optics.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/sampling/warps.h"

namespace lancer {

namespace {

class PhongMaterial final : public Material {
 public:
  PhongMaterial(const Params& params, BuildContext& context) {
    readCommon(params, context);
    kd_ = readColorInput(params, "kd", Color(0.5f), context);
    ks_ = readColorInput(params, "ks", Color(0.f), context);
    shininess_ = readScalarInput(params, "shininess", 20.0, false, context);
    blinn_ = params.choice("highlight", {"phong", "blinn"}, "phong") == "blinn";
    Color sum = kd_.upperBound() + ks_.upperBound() + kr.upperBound() + kt.upperBound();
    const char* channel[] = {"red", "green", "blue"};
    for (int i = 0; i < 3; ++i)
      if (sum[i] > 1.0f + 1e-6f)
        params.fail("", "kd + ks + kr + kt exceeds 1 in the " + std::string(channel[i]) + " channel (" +
                            std::to_string(sum[i]) + "): the surface would reflect more light than it receives");
  }

  Color brdf(const ShadingContext& sc, const Vec3f& wi) const override {
    Color f = kd_.eval(sc.texture) * kInvPi;
    if (ks_.isZero()) return f;
    float n = shininess(sc);
    float cosAlpha;
    float norm;
    if (blinn_) {
      Vec3f h = wi + sc.wo;
      float len = length(h);
      if (len == 0) return f;
      cosAlpha = dot(sc.n, h / len);
      norm = (n + 8) / (8 * kPi);
    } else {
      Vec3f r = sc.n * (2 * dot(sc.n, wi)) - wi;
      cosAlpha = dot(r, sc.wo);
      norm = (n + 2) / (2 * kPi);
    }
    if (cosAlpha > 0) f += ks_.eval(sc.texture) * (norm * std::pow(cosAlpha, n));
    return f;
  }

  Color diffuse(const ShadingContext& sc) const override { return kd_.eval(sc.texture); }
  bool usesTextures() const override {
    return Material::usesTextures() || kd_.texture || ks_.texture || shininess_.texture;
  }

  bool hasSmoothLobes(const ShadingContext&) const override { return !kd_.isZero() || !ks_.isZero(); }

  float pdf(const ShadingContext& sc, const Vec3f& wi) const override {
    Lobes l = lobes(sc);
    return smoothPdf(sc, wi, l);
  }

  bool sample(const ShadingContext& sc, float uLobe, Vec2f u, BsdfSample& out) const override {
    Lobes l = lobes(sc);
    if (l.total <= 0) return false;
    float x = uLobe * l.total;
    if (x < l.w[0] + l.w[1]) {
      Vec3f wi;
      if (x < l.w[0]) {
        wi = Frame(sc.n).toWorld(squareToCosineHemisphere(u));
      } else if (blinn_) {
        Vec3f h = Frame(sc.n).toWorld(squareToCosinePower(u, shininess(sc)));
        if (dot(sc.wo, h) <= 0) return false;
        wi = reflectDirection(sc.wo, h);
      } else {
        wi = Frame(reflectDirection(sc.wo, sc.n)).toWorld(squareToCosinePower(u, shininess(sc)));
      }
      return finishSmoothSample(sc, wi, smoothPdf(sc, wi, l), out);
    }
    int which = x < l.w[0] + l.w[1] + l.w[2] ? 0 : 1;
    sampleIdealLobe(sc, which, which == 0 ? l.kr : l.kt, l.w[2 + which] / l.total, out);
    return dot(sc.ng, out.wi) != 0;
  }

 private:
  struct Lobes {
    float w[4] = {0, 0, 0, 0};  // diffuse, glossy, mirror, transmission
    float total = 0;
    Color kr, kt;
  };
  Lobes lobes(const ShadingContext& sc) const {
    Lobes l;
    l.w[0] = channelMean(kd_.eval(sc.texture));
    l.w[1] = channelMean(ks_.eval(sc.texture));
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
      float lobe;
      if (blinn_) {
        Vec3f h = wi + sc.wo;
        float len = length(h);
        if (len == 0) return p / l.total;
        h = h / len;
        float oh = dot(sc.wo, h);
        lobe = oh > 0 ? cosinePowerPdf(dot(sc.n, h), shininess(sc)) / (4 * oh) : 0.0f;
      } else {
        lobe = cosinePowerPdf(dot(reflectDirection(sc.wo, sc.n), wi), shininess(sc));
      }
      p += l.w[1] * lobe;
    }
    return p / l.total;
  }

  ColorInput kd_, ks_;
  float shininess(const ShadingContext& sc) const { return std::max(0.0f, shininess_.eval(sc.texture)); }
  ScalarInput shininess_;
  bool blinn_ = false;
};

}  // namespace

LANCER_REGISTER_TYPE(Material, "phong",
                     [](const Params& p, BuildContext& c) -> std::unique_ptr<Material> {
                       return std::make_unique<PhongMaterial>(p, c);
                     });

}  // namespace lancer
