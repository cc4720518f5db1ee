#include "core/integrators/integrator.h"

#include "core/scene/params.h"

namespace lancer {

void Integrator::readCommon(const Params& params) {
  settings.type = params.string("type");
  settings.maxDepth = params.integer("max_depth", 8, 1);
  settings.minContribution = float(params.nonNegative("min_contribution", 0.001));
}

}  // namespace lancer
