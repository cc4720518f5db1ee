// "aov": primary visibility only. Each camera ray is traced once and the first hit's
// data is written: the colour channels hold the albedo (kd), and the albedo, normal and
// depth AOVs are filled as under any integrator. No lights, no secondary rays. Used to
// look at a scene's geometry quickly, and by the primary-ray benchmark to measure the
// engine's overhead over bare Embree.
#include "core/integrators/integrator.h"
#include "core/plugin/registry.h"
#include "core/scene/build_context.h"

namespace lancer {

namespace {

class AovIntegrator final : public Integrator {
 public:
  explicit AovIntegrator(const Params& params) { readCommon(params); }
  bool usesLighting() const override { return false; }

  CameraSample trace(const Scene& scene, const Ray& ray, SampleStream&, RayCounters& counters) const override {
    CameraSample out;
    ++counters.camera;
    if (!isValidRay(ray)) {
      ++counters.invalid;
      return out;
    }
    RayHit rh;
    if (!scene.accelerator->intersect(ray, rh)) {
      out.radiance = scene.background;
      return out;
    }
    const SceneObject& object = scene.objects[rh.geomId];
    SurfaceHit hit = object.shape->surfaceHit(ray, rh);
    Vec3f wo = -ray.direction;
    Vec3f ng = faceForward(hit.ng, wo);
    ShadingContext sc{hit.p, faceForward(object.shading == ShadingMode::Flat ? hit.ng : hit.ns, ng), ng, wo,
                      TextureQuery{hit.p, hit.objectP, hit.uv}};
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
