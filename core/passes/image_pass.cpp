#include "core/passes/image_pass.h"

#include "core/effects/effects.h"

namespace lancer {

void ImagePass::declareEffects(EffectsBuilder& b) const {
  std::string effect = "image_pass " + name;
  b.request(effect, "the '" + type + "' part adds light into the image after the tiles");
  b.handle(effect);  // render() runs every image pass, whatever the integrator
}

}  // namespace lancer
