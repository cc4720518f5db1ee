// "test_nonfinite": a test-only integrator that returns NaN or Inf on purpose, the control
// of the torture suite (tests/python/test_torture.py): the suite requires the report's
// `nonfinite_samples` to be 0, which proves something only if the counter counts. Not
// part of the scene contract.
//
//   "integrator": {"type": "test_nonfinite", "radiance": "nan", "aov": "finite"}
//
// Every camera ray that hits something returns, as its radiance, NaN ("nan"), +Inf
// ("inf"), -Inf ("-inf") or 1 ("finite"); its albedo, normal and depth are NaN when
// `aov` is "nan", else finite. A ray that misses returns a finite black sample. The
// render loop's keepFinite then counts one non-finite sample per hit for each of the
// two parts that is not finite.
#include <limits>

#include "core/integrators/integrator.h"
#include "core/integrators/visibility.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"

LANCER_PLUGIN()

namespace {

using namespace lancer;

float valueOf(const std::string& name) {
  if (name == "nan") return std::numeric_limits<float>::quiet_NaN();
  if (name == "inf") return std::numeric_limits<float>::infinity();
  if (name == "-inf") return -std::numeric_limits<float>::infinity();
  return 1.0f;
}

class NonFiniteIntegrator final : public Integrator {
 public:
  explicit NonFiniteIntegrator(const Params& p)
      : radiance_(valueOf(p.choice("radiance", {"nan", "inf", "-inf", "finite"}, "nan"))),
        aov_(valueOf(p.choice("aov", {"nan", "finite"}, "finite"))) {
    readCommon(p);
  }

  bool usesLighting() const override { return false; }

  bool takesTracedCameraRays() const override { return true; }
  CameraSample trace(const Scene& scene, const CameraRay& camera, SampleStream&,
                     RayCounters& counters) const override {
    CameraSample out;
    Ray ray;
    RayHit rh;
    if (!firstCameraHit(scene, camera, counters, ray, rh)) return out;
    out.alpha = 1;
    // Only the green channel: one bad channel must be enough to be caught.
    out.radiance = Color(0.5f, radiance_, 0.5f);
    out.albedo = Color(aov_ == 1.0f ? 0.5f : aov_);
    out.normal = Vec3f(0, 0, aov_ == 1.0f ? 1.0f : aov_);
    out.depth = aov_ == 1.0f ? 1.0f : aov_;
    return out;
  }

 private:
  float radiance_, aov_;
};

}  // namespace

LANCER_REGISTER_TYPE(Integrator, "test_nonfinite",
                     [](const Params& p, BuildContext&) -> std::unique_ptr<Integrator> {
                       return std::make_unique<NonFiniteIntegrator>(p);
                     });
