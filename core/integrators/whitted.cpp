// "whitted": the seed's recursive ray tracer; the class is in whitted.h.
#include "core/integrators/whitted.h"

#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"

namespace lancer {

LANCER_REGISTER_TYPE(Integrator, "whitted",
                     [](const Params& p, BuildContext&) -> std::unique_ptr<Integrator> {
                       return std::make_unique<WhittedIntegrator>(p);
                     });

}  // namespace lancer
