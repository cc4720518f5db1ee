#include "core/materials/material.h"

#include <cmath>

#include "core/effects/effects.h"
#include "core/math/optics.h"
#include "core/plugin/build_context.h"
#include "core/sampling/warps.h"

namespace lancer {

bool Material::usesTextures() const {
  return kr.texture || kt.texture || transparency.texture || alpha.input.texture || normalPerturbation.enabled();
}

void Material::declareEffects(EffectsBuilder& b) const {
  std::string label = "'" + (name.empty() ? std::string("(unnamed)") : name) + "'";
  if (!kr.isZero()) b.request("reflection", "kr > 0 in", label);
  if (!kt.isZero()) {
    b.request("refraction", "kt > 0 in", label);
    // Total internal reflection sends the kt weight to the mirror ray.
    b.request("reflection", "total internal reflection in", label);
  }
  if (transparency.enabled()) {
    b.request("transparency", "transparency in", label);
    b.request("transparent_shadows", "shadow rays pass transparent surfaces, attenuated by t");
  }
  if (usesTextures()) b.request("textures", "textures in", label);
  if (!isBlack(emission)) b.request("emission", "emission in", label);
  if (normalPerturbation.enabled()) {
    b.request("bump_mapping", "bump or normal_map in", label);
    b.request("ray_differentials", "bump mapping differentiates at the footprint's scale");
  }
  if (alpha.enabled())
    b.request("alpha_cutouts", "alpha < 1 in {}: camera, secondary and shadow rays skip the holes", label);
}

Color Material::eval(const ShadingContext& sc, const Vec3f& wi) const {
  if (dot(sc.n, wi) <= 0 || dot(sc.ng, wi) <= 0) return Color(0.f);
  return brdf(sc, wi);
}

float Material::pdf(const ShadingContext& sc, const Vec3f& wi) const {
  if (dot(sc.ng, wi) <= 0) return 0;
  return cosineHemispherePdf(dot(sc.n, wi));
}

bool Material::sample(const ShadingContext& sc, float, Vec2f u, BsdfSample& out) const {
  Frame frame(sc.n);
  Vec3f wi = frame.toWorld(squareToCosineHemisphere(u));
  float cosTheta = dot(sc.n, wi);
  if (cosTheta <= 0 || dot(sc.ng, wi) <= 0) return false;
  out.wi = wi;
  out.pdf = cosineHemispherePdf(cosTheta);
  out.weight = brdf(sc, wi) * (cosTheta / out.pdf);
  out.delta = false;
  out.transmission = false;
  out.etaScale = 1;
  return !isBlack(out.weight);
}

void Material::whittedWeights(const ShadingContext& sc, Color& mirror, Color& transmit) const {
  mirror = kr.eval(sc.texture);
  transmit = kt.eval(sc.texture);
}

void Material::sampleIdealLobe(const ShadingContext& sc, int which, const Color& weight, float probability,
                               BsdfSample& out) const {
  out.delta = true;
  out.pdf = probability;
  out.weight = weight / probability;
  out.etaScale = 1;
  out.transmission = false;
  if (which == 1) {
    float eta = sc.frontFace ? 1 / ior : ior;  // n_incident / n_transmitted
    Vec3f wt;
    if (refractDirection(sc.wo, sc.n, eta, wt)) {
      out.wi = wt;
      out.transmission = true;
      return;
    }
  }
  out.wi = reflectDirection(sc.wo, sc.n);
}

void Material::readSurfaceCommon(const Params& params, BuildContext& context) {
  name = params.string("name", "");
  emission = params.color("emission", Color(0.f));
  twoSided = params.boolean("two_sided", false);
  normalPerturbation = readNormalPerturbation(params, context);
  alpha.input = readScalarInput(params, "alpha", 1.0, false, context);
  if (!alpha.input.texture && alpha.input.value > 1)
    params.fail("alpha", "expected a number in [0, 1], got " + describeJson(params.raw("alpha")));
  if (alpha.enabled() && !isBlack(emission))
    params.fail("alpha",
                "an emitting material cannot have alpha (its light would still shine from the holes)");
  if (params.has("transparency")) {
    const Json& t = params.raw("transparency");
    if (t.is_object() && t.contains("texture")) {
      transparency.kind = Transparency::Kind::Textured;
      transparency.texture =
          context.texture(params, "transparency", *params.textureReference("transparency"));
    } else if (t.is_number()) {
      transparency.kind = Transparency::Kind::Constant;
      transparency.t = float(params.nonNegative("transparency"));
      if (transparency.t > 1)
        params.fail("transparency", "expected a number in [0, 1], got " + describeJson(t));
    } else {
      Params tp = params.object("transparency");
      transparency.kind = Transparency::Kind::Curved;
      transparency.tMin = float(tp.nonNegative("t_min"));
      transparency.tMax = float(tp.nonNegative("t_max"));
      transparency.m = float(tp.positive("m"));
      if (transparency.tMin > 1) tp.fail("t_min", "expected a number in [0, 1]");
      if (transparency.tMax > 1) tp.fail("t_max", "expected a number in [0, 1]");
      tp.finish();
    }
  }
}

void Material::readCommon(const Params& params, BuildContext& context) {
  name = params.string("name", "");
  kr = readColorInput(params, "kr", Color(0.f), context);
  kt = readColorInput(params, "kt", Color(0.f), context);
  ior = float(params.positive("ior", 1.5));
  readSurfaceCommon(params, context);  // emission, two_sided, transparency, alpha, bump
}

float fresnelDielectric(float cosThetaI, float eta) {
  cosThetaI = std::clamp(cosThetaI, -1.0f, 1.0f);
  if (cosThetaI < 0) {  // leaving the medium
    eta = 1 / eta;
    cosThetaI = -cosThetaI;
  }
  float sin2T = (1 - cosThetaI * cosThetaI) / (eta * eta);
  if (sin2T >= 1) return 1;  // total internal reflection
  float cosT = std::sqrt(1 - sin2T);
  float rParallel = (eta * cosThetaI - cosT) / (eta * cosThetaI + cosT);
  float rPerpendicular = (cosThetaI - eta * cosT) / (cosThetaI + eta * cosT);
  return 0.5f * (rParallel * rParallel + rPerpendicular * rPerpendicular);
}

Color fresnelConductor(float cosThetaI, const Color& eta, const Color& k) {
  // PBRT's FrConductor (after Born & Wolf), with a^2 + b^2 = |n^2 - sin^2|.
  float c = std::clamp(cosThetaI, 0.0f, 1.0f);
  float c2 = c * c, s2 = 1 - c2;
  Color out;
  for (int i = 0; i < 3; ++i) {
    float e2 = eta[i] * eta[i], k2 = k[i] * k[i];
    float t0 = e2 - k2 - s2;
    float a2b2 = std::sqrt(std::max(0.0f, t0 * t0 + 4 * e2 * k2));
    float t1 = a2b2 + c2;
    float a = std::sqrt(std::max(0.0f, 0.5f * (a2b2 + t0)));
    float t2 = 2 * c * a;
    float rs = (t1 - t2) / (t1 + t2);
    float t3 = c2 * a2b2 + s2 * s2;
    float t4 = t2 * s2;
    float rp = rs * (t3 - t4) / (t3 + t4);
    out[i] = t1 + t2 > 0 ? std::clamp(0.5f * (rp + rs), 0.0f, 1.0f) : 1.0f;
  }
  return out;
}

bool Material::finishSmoothSample(const ShadingContext& sc, const Vec3f& wi, float pdf,
                                  BsdfSample& out) const {
  float cosTheta = dot(sc.n, wi);
  if (cosTheta <= 0 || dot(sc.ng, wi) <= 0 || !(pdf > 0)) return false;
  out.wi = wi;
  out.pdf = pdf;
  out.weight = brdf(sc, wi) * (cosTheta / pdf);
  out.delta = out.transmission = false;
  out.etaScale = 1;
  return true;
}

}  // namespace lancer
