// "kajiya_kay": the seed's hair shading (3.7.4.3, after Kajiya and Kay 1989 and LeBlanc et
// al. 1991),
//
//   H = L_A K_A + sum_i S_i L_i (K_D sin(theta) + K_S cos^n(phi + theta - pi)),
//
//   {"type": "kajiya_kay", "kd": [0.45, 0.3, 0.15], "ks": [0.3, 0.3, 0.3], "shininess": 60}
//
// with, at a point of a strand of unit tangent T (the curve's dp/du), L the unit direction
// to light i and E the unit direction to the eye:
//   theta, the angle between T and L:  cos(theta) = T . L, sin(theta) = sqrt(1 - (T . L)^2);
//   phi,   the angle between T and E:  cos(phi) = T . E;
//   cos(phi + theta - pi) = sin(phi) sin(theta) - cos(phi) cos(theta), which is 1 when E
//   lies on the cone of mirror directions of L about the strand (phi = pi - theta), and is
//   taken as 0 where it is negative (the highlight has one side).
// The diffuse term is Lambert's law integrated over the half of the fibre that faces the
// light (Kajiya and Kay): it depends on the light alone, so a strand is lit from every
// side, and the material is a fibre (Material::fiber).
//
// Units. lancer's lights are physical (SCENE_FORMAT.md), and its `phong` divides the
// seed's kd by pi to make a BRDF of it; kajiya_kay does the same, so that the term a
// light adds is
//   f |N . L| L_i = (K_D sin(theta) + K_S cos^n(phi + theta - pi)) / pi * L_i,
// L_i the light's irradiance value (I / r^2, E, ...), S_i the shadow method's
// transmittance (ray-traced or a deep shadow map). The ambient term is K_A times the
// `ambient` light under whitted, as for every material.
//
// Under path the same function is sampled as the BRDF it is, uniformly over the sphere
// (pdf 1 / (4 pi)). It is not energy-conserving: the diffuse term alone returns
// K_D pi of a uniform unit environment (the integral of sin(theta) over the sphere is
// pi^2), and the report says so. Use "hair" for an energy-conserving fibre.
//
// Keys: kd (default [0.4, 0.25, 0.12]), ks (default 0.2), shininess n (default 40, > 0),
// ka (default kd; the ambient factor and the albedo), each colour a constant or a
// texture (the texture "attribute" of name "color" follows each strand's own colour);
// and the common name, emission, transparency (shadow rays and deep shadows pass
// through strands attenuated by it), alpha.
#include <cmath>

#include "core/effects/effects.h"
#include "core/materials/material.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/sampling/warps.h"

namespace lancer {

namespace {

class KajiyaKayMaterial final : public Material {
 public:
  KajiyaKayMaterial(const Params& params, BuildContext& context) {
    readSurfaceCommon(params, context);
    kd_ = readColorInput(params, "kd", Color(0.4f, 0.25f, 0.12f), context);
    ks_ = readColorInput(params, "ks", Color(0.2f), context);
    ka_ = params.has("ka") ? readColorInput(params, "ka", Color(0.f), context) : kd_;
    shininess_ = float(params.positive("shininess", 40.0));
    fiber = true;
    context.note(params.path() +
                 ": kajiya_kay is not energy-conserving (under path it can return more light than it "
                 "receives; use 'hair' for a physically based fibre)");
  }

  // (K_D sin(theta) + K_S cos^n(phi + theta - pi)) / pi, divided by |N . L| (a fibre).
  Color brdf(const ShadingContext& sc, const Vec3f& wi) const override {
    float cosN = std::abs(dot(sc.n, wi));
    if (!(cosN > 0)) return Color(0.f);
    return scattering(sc, wi) / cosN;
  }
  Color eval(const ShadingContext& sc, const Vec3f& wi) const override { return brdf(sc, wi); }
  float pdf(const ShadingContext&, const Vec3f&) const override { return kInv4Pi; }

  bool sample(const ShadingContext& sc, float, Vec2f u, BsdfSample& out) const override {
    out.wi = squareToUniformSphere(u);
    out.pdf = kInv4Pi;
    out.weight = scattering(sc, out.wi) * (1 / kInv4Pi);  // f |N . L| / pdf
    out.delta = false;
    out.transmission = dot(out.wi, sc.ng) < 0;
    out.etaScale = 1;
    return !isBlack(out.weight);
  }

  Color diffuse(const ShadingContext& sc) const override { return ka_.eval(sc.texture); }
  bool usesTextures() const override {
    return Material::usesTextures() || kd_.texture || ks_.texture || ka_.texture;
  }
  // The tangent reaches the shading point with the texture query: the effect that fills it.
  void declareEffects(EffectsBuilder& b) const override {
    Material::declareEffects(b);
    b.request("textures", "{} reads the strands' tangents (dp/du)", "'" + name + "'");
  }

 private:
  static constexpr float kInv4Pi = 0.25f * kInvPi;

  // The unit tangent: the curve's dp/du, or any direction across N on shapes without one.
  static Vec3f tangent(const ShadingContext& sc) {
    float len = length(sc.texture.dpdu);
    if (len > 0 && std::isfinite(len)) return sc.texture.dpdu / len;
    return Frame(sc.n).s;
  }

  // The seed's bracket over pi: f |N . L|.
  Color scattering(const ShadingContext& sc, const Vec3f& wi) const {
    Vec3f t = tangent(sc);
    float cosTheta = std::clamp(dot(t, wi), -1.0f, 1.0f), cosPhi = std::clamp(dot(t, sc.wo), -1.0f, 1.0f);
    float sinTheta = std::sqrt(std::max(0.0f, 1 - cosTheta * cosTheta));
    float sinPhi = std::sqrt(std::max(0.0f, 1 - cosPhi * cosPhi));
    float highlight = sinPhi * sinTheta - cosPhi * cosTheta;  // cos(phi + theta - pi)
    Color c = kd_.eval(sc.texture) * sinTheta;
    if (highlight > 0) c += ks_.eval(sc.texture) * std::pow(highlight, shininess_);
    return c * kInvPi;
  }

  ColorInput kd_, ks_, ka_;
  float shininess_ = 40;
};

}  // namespace

LANCER_REGISTER_TYPE(Material, "kajiya_kay",
                     [](const Params& p, BuildContext& c) -> std::unique_ptr<Material> {
                       return std::make_unique<KajiyaKayMaterial>(p, c);
                     });

}  // namespace lancer
