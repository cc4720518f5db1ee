#include "core/integrators/integrator.h"

#include "core/effects/effects.h"
#include "core/params/params.h"

namespace lancer {

void Integrator::readCommon(const Params& params) {
  settings.type = params.string("type");
  settings.maxDepth = params.integer("max_depth", 8, 1);
  settings.minContribution = float(params.nonNegative("min_contribution", 0.001));
}

std::string Integrator::noSecondaryRaysReason() const {
  if (!usesLighting()) return "the '" + settings.type + "' integrator traces camera rays only";
  if (settings.maxDepth < 2)
    return "max_depth " + std::to_string(settings.maxDepth) + " leaves no segment after the camera ray";
  return "";
}

bool Integrator::declareSecondaryRays(EffectsBuilder& b, std::initializer_list<const char*> effects) const {
  std::string why = noSecondaryRaysReason();
  for (const char* effect : effects)
    if (!why.empty()) b.block(effect, why);
  return why.empty();
}

}  // namespace lancer
