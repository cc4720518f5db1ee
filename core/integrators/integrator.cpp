#include "core/integrators/integrator.h"

#include "core/effects/effects.h"
#include "core/params/params.h"

namespace lancer {

void Integrator::readCommon(const Params& params) {
  settings.type = params.string("type");
  settings.maxDepth = params.integer("max_depth", 8, 1);
  settings.minContribution = float(params.nonNegative("min_contribution", 0.001));
}

bool Integrator::declareSecondaryRays(EffectsBuilder& b, std::initializer_list<const char*> effects) const {
  if (usesLighting() && settings.maxDepth >= 2) return true;
  std::string why = usesLighting() ? "max_depth " + std::to_string(settings.maxDepth) +
                                         " leaves no segment after the camera ray"
                                   : "the '" + settings.type + "' integrator traces camera rays only";
  for (const char* effect : effects) b.block(effect, why);
  return false;
}

}  // namespace lancer
