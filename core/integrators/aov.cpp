// "aov": primary visibility only. Each camera ray is traced once and the first hit's
// data is written: the colour channels hold the albedo (kd), and the albedo, normal and
// depth AOVs are filled as under any integrator. No lights, no secondary rays. Used to
// look at a scene's geometry quickly, and by the primary-ray benchmark to measure the
// engine's overhead over bare Embree.
#include "core/effects/effects.h"
#include "core/geometry/shape.h"
#include "core/integrators/integrator.h"
#include "core/integrators/shading.h"
#include "core/integrators/visibility.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"

namespace lancer {

namespace {

class AovIntegrator final : public Integrator {
 public:
  explicit AovIntegrator(const Params& params) { readCommon(params); }
  bool usesLighting() const override { return false; }
  void declareEffects(EffectsBuilder& b, const Scene&) const override {
    declareSecondaryRays(b, {"direct_lighting", "area_light_sampling", "reflection", "refraction",
                             "transparency", "emission", "ambient", "environment", "media"});
  }

  CameraSample trace(const Scene& scene, const Ray& cameraRay, const RayDifferential& differential,
                     SampleStream&, RayCounters& counters) const override {
    CameraSample out;
    ++counters.camera;
    Ray ray = cameraRay;
    if (!isValidRay(ray)) {
      ++counters.invalid;
      return out;
    }
    RayHit rh;
    if (!intersectSurface(scene, ray, rh)) {
      out.radiance = scene.background;
      return out;
    }
    ShadedHit shaded = shadeHit(scene, ray, differential, rh);
    const SceneObject& object = *shaded.object;
    const SurfaceHit& hit = shaded.hit;
    const ShadingContext& sc = shaded.sc;
    out.alpha = 1;
    out.albedo = object.material->diffuse(sc);
    out.radiance = out.albedo;
    out.normal = sc.n;
    out.depth = scene.camera->depth(hit.p);
    return out;
  }
};

}  // namespace

LANCER_REGISTER_TYPE(Integrator, "aov", [](const Params& p, BuildContext&) -> std::unique_ptr<Integrator> {
  return std::make_unique<AovIntegrator>(p);
});

}  // namespace lancer
