#include "core/lights/light.h"

#include "core/effects/effects.h"
#include "core/params/params.h"
#include "core/plugin/registry.h"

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

// `ray`, the default shadow method, is the core's traced shadow itself: its factory builds
// no object (Light::shadowMethod stays null). It is registered so that the category
// knows it: an unknown name is an error listing it beside the plugins' methods.
LANCER_REGISTER_IN(lancer::ShadowMethod, "shadow_method", "ray",
                   [](const lancer::Params&, lancer::BuildContext&) -> std::unique_ptr<lancer::ShadowMethod> {
                     return nullptr;
                   });
