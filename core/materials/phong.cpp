// "phong": the seed's Phong model (3.2.2.1), energy-normalised so that the same BRDF
// serves the Whitted and the path integrator:
//   f = kd / pi + ks (n + 2) / (2 pi) cos^n(alpha),  alpha between R (wi mirrored about N) and O,
// or with highlight "blinn":
//   f = kd / pi + ks (n + 8) / (8 pi) cos^n(alpha),  alpha between N and H = (wi + wo) / |wi + wo|.
// Keys: kd, ks (colours or textures), shininess n, highlight ("phong" | "blinn"), and the
// common kr, kt, ior, emission, two_sided, transparency. kd + ks + kr + kt may not exceed 1.
#include <cmath>

#include "core/materials/material.h"
#include "core/plugin/registry.h"
#include "core/scene/build_context.h"

namespace lancer {

namespace {

class PhongMaterial final : public Material {
 public:
  PhongMaterial(const Params& params, BuildContext& context) {
    readCommon(params, context);
    kd_ = readColorInput(params, "kd", Color(0.5f), context);
    ks_ = readColorInput(params, "ks", Color(0.f), context);
    shininess_ = float(params.nonNegative("shininess", 20.0));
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
    float cosAlpha;
    float norm;
    if (blinn_) {
      Vec3f h = wi + sc.wo;
      float len = length(h);
      if (len == 0) return f;
      cosAlpha = dot(sc.n, h / len);
      norm = (shininess_ + 8) / (8 * kPi);
    } else {
      Vec3f r = sc.n * (2 * dot(sc.n, wi)) - wi;
      cosAlpha = dot(r, sc.wo);
      norm = (shininess_ + 2) / (2 * kPi);
    }
    if (cosAlpha > 0) f += ks_.eval(sc.texture) * (norm * std::pow(cosAlpha, shininess_));
    return f;
  }

  Color diffuse(const ShadingContext& sc) const override { return kd_.eval(sc.texture); }
  bool usesTextures() const override { return Material::usesTextures() || kd_.texture || ks_.texture; }

 private:
  ColorInput kd_, ks_;
  float shininess_ = 20;
  bool blinn_ = false;
};

}  // namespace

LANCER_REGISTER_TYPE(Material, "phong",
                     [](const Params& p, BuildContext& c) -> std::unique_ptr<Material> {
                       return std::make_unique<PhongMaterial>(p, c);
                     });

}  // namespace lancer
