#include "core/passes/pass.h"

#include "core/effects/effects.h"

namespace lancer {

void Pass::declareEffects(EffectsBuilder& b) const {
  std::string effect = "pass " + name;
  b.request(effect, "the '" + type + "' pass runs before the image");
  b.handle(effect);  // render() runs every pass, whatever the integrator
}

}  // namespace lancer
