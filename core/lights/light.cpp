#include "core/lights/light.h"

#include "core/effects/effects.h"
#include "core/params/params.h"

namespace lancer {

void Light::readCommon(const Params& params) {
  type = params.string("type");
  name = params.string("name", "");
  shadows = params.boolean("shadows", true);
}

void Light::declareEffects(EffectsBuilder& b, const std::string& label) const {
  if (isAmbient()) {
    b.request("ambient", "an ambient light is present");
    return;
  }
  if (isEnvironment()) {
    b.request("environment", "environment lights", label);
    return;
  }
  b.request("direct_lighting", "the scene has lights other than ambient");
  if (isArea()) b.request("area_light_sampling", "area lights {}: soft shadows and penumbrae", label);
}

}  // namespace lancer
