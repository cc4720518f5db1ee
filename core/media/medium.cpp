#include "core/media/medium.h"

#include "core/effects/effects.h"

namespace lancer {

void Medium::declareEffects(EffectsBuilder& b, const std::string& where) const {
  b.request("media",
            "{}: null-collision tracking against the majorant, ratio tracking on shadow rays, MIS with phase "
            "sampling",
            "'" + name + "' " + where);
}

}  // namespace lancer
