#include "core/materials/material.h"

#include <cmath>

#include "core/scene/build_context.h"

namespace lancer {

bool Material::usesTextures() const { return kr.texture || kt.texture; }

void Material::readCommon(const Params& params, BuildContext& context) {
  name = params.string("name", "");
  kr = readColorInput(params, "kr", Color(0.f), context);
  kt = readColorInput(params, "kt", Color(0.f), context);
  ior = float(params.positive("ior", 1.5));
  emission = params.color("emission", Color(0.f));
  twoSided = params.boolean("two_sided", false);
  if (params.has("transparency")) {
    const Json& t = params.raw("transparency");
    if (t.is_number()) {
      transparency.kind = Transparency::Kind::Constant;
      transparency.t = float(params.nonNegative("transparency"));
      if (transparency.t > 1) params.fail("transparency", "expected a number in [0, 1], got " + describeJson(t));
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

}  // namespace lancer
