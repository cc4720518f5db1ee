// "aov": primary visibility only. Each camera ray is traced once and the first hit's
// data is written: the colour channels hold the albedo (kd), and the albedo, normal and
// depth AOVs are filled as under any integrator. No lights, no secondary rays. Used to
// look at a scene's geometry quickly, and by the primary-ray benchmark to measure the
// engine's overhead over bare Embree.
#include "core/integrators/integrator.h"
#include "core/integrators/shading.h"
#include "core/integrators/visibility.h"
#include "core/plugin/registry.h"
#include "core/scene/build_context.h"

namespace lancer {

namespace {

class AovIntegrator final : public Integrator {
 public:
  explicit AovIntegrator(const Params& params) { readCommon(params); }
  bool usesLighting() const override { return false; }

  CameraSample trace(const Scene& scene, const Ray& cameraRay, const RayDifferential& differential,
                     SampleStream&, RayCounters& counters) const override {
    CameraSample out;
    ++counters.camera;
    if (!isValidRay(cameraRay)) {
      ++counters.invalid;
      return out;
    }
    // intersectSurface, with the ray copied for cut-outs to move on only after the first
    // intersection: a copy made at once would read the ray before the camera's stores to
    // it have completed, a store-forwarding stall on every camera ray.
    RayHit rh;
    bool hit = scene.accelerator->intersect(cameraRay, rh);
    Ray ray = cameraRay;
    if (hit && scene.effects.alphaCutouts) hit = continuePastCutouts(scene, ray, rh);
    if (!hit) {
      out.radiance = scene.background;
      return out;
    }
    ShadedHit shaded = shadeHit(scene, ray, differential, rh);
    Color albedo = shaded.object->material->diffuse(shaded.sc);
    return {albedo, 1.0f, albedo, shaded.sc.n, scene.camera->depth(shaded.hit.p)};
  }
};

}  // namespace

LANCER_REGISTER_TYPE(Integrator, "aov", [](const Params& p, BuildContext&) -> std::unique_ptr<Integrator> {
  return std::make_unique<AovIntegrator>(p);
});

}  // namespace lancer
