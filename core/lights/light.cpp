#include "core/lights/light.h"

#include "core/scene/params.h"

namespace lancer {

void Light::readCommon(const Params& params) {
  type = params.string("type");
  name = params.string("name", "");
  shadows = params.boolean("shadows", true);
}

}  // namespace lancer
