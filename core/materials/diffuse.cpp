// "diffuse": an ideal Lambertian reflector, f = reflectance / pi.
// Keys: reflectance (colour or texture, default 0.5; at most 1 per channel), and the common
// name, emission, two_sided, transparency. Under path: cosine-sampled, weight = reflectance.
// Under whitted: the same BRDF for direct light, reflectance as the ambient factor, no
// mirror or transmission recursion (it is phong with kd = reflectance, ks = 0).
#include "core/materials/material.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/sampling/warps.h"

namespace lancer {

namespace {

class DiffuseMaterial final : public Material {
 public:
  DiffuseMaterial(const Params& params, BuildContext& context) {
    readSurfaceCommon(params, context);
    reflectance_ = readColorInput(params, "reflectance", Color(0.5f), context);
    Color r = reflectance_.upperBound();
    const char* channel[] = {"red", "green", "blue"};
    for (int i = 0; i < 3; ++i)
      if (r[i] > 1.0f + 1e-6f)
        params.fail("reflectance", "exceeds 1 in the " + std::string(channel[i]) + " channel (" + std::to_string(r[i]) +
                                       "): the surface would reflect more light than it receives");
  }

  Color brdf(const ShadingContext& sc, const Vec3f&) const override { return reflectance_.eval(sc.texture) * kInvPi; }
  Color diffuse(const ShadingContext& sc) const override { return reflectance_.eval(sc.texture); }
  bool usesTextures() const override { return Material::usesTextures() || reflectance_.texture; }

  bool sample(const ShadingContext& sc, float, Vec2f u, BsdfSample& out) const override {
    Vec3f wi = Frame(sc.n).toWorld(squareToCosineHemisphere(u));
    float cosTheta = dot(sc.n, wi);
    if (cosTheta <= 0 || dot(sc.ng, wi) <= 0) return false;
    out.wi = wi;
    out.pdf = cosineHemispherePdf(cosTheta);
    out.weight = reflectance_.eval(sc.texture);
    out.delta = out.transmission = false;
    out.etaScale = 1;
    return !isBlack(out.weight);
  }

 private:
  ColorInput reflectance_;
};

}  // namespace

LANCER_REGISTER_TYPE(Material, "diffuse", [](const Params& p, BuildContext& c) -> std::unique_ptr<Material> {
  return std::make_unique<DiffuseMaterial>(p, c);
});

}  // namespace lancer
