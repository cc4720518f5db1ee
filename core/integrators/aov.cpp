// "aov": primary visibility only. Each camera ray is traced once and the first hit's
// data is written: the colour channels hold the albedo (kd), and the albedo, normal and
// depth AOVs are filled as under any integrator. No lights, no secondary rays. Used to
// look at a scene's geometry quickly, and by the primary-ray benchmark to measure the
// engine's overhead over bare Embree.
#include <vector>

#include "core/effects/core_effects.h"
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

  void prepare(const Scene& scene) override {
    // Without textures, footprints or bump, a material's diffuse reflectance is one colour
    // (Material::diffuse) and the frame is all the shading there is: each object's albedo
    // is looked up here, once.
    plainScene_ = nullptr;
    albedo_.clear();
    // Scenes with instances take the general path: their hits resolve through objectOf.
    const Effects& e = scene.effects;
    if (e.runs(effects::kTextures) || e.runs(effects::kRayDifferentials) || e.runs(effects::kBump)) return;
    ShadingContext anywhere;
    for (const SceneObject& o : scene.objects) {
      if (!o.instanced.empty()) return albedo_.clear();
      albedo_.push_back(o.material->diffuse(anywhere));
    }
    plainScene_ = &scene;
  }

  bool takesTracedCameraRays() const override { return true; }

  CameraSample trace(const Scene& scene, const CameraRay& camera, SampleStream&,
                     RayCounters& counters) const override {
    const Ray& cameraRay = camera.ray;
    CameraSample out;
    ++counters.camera;
    if (!isValidRay(cameraRay)) {
      ++counters.invalid;
      return out;
    }
    // intersectCameraRay, with the ray copied for cut-outs to move on only after the first
    // intersection: a copy made at once would read the ray before the camera's stores to
    // it have completed, a store-forwarding stall on every camera ray.
    RayHit rh;
    bool hit = camera.traced ? camera.found : scene.accelerator->intersect(cameraRay, rh);
    if (camera.traced && hit) rh = camera.hit;
    Ray ray = cameraRay;
    if (hit && scene.effects.runs(effects::kAlphaCutouts)) hit = continuePastCutouts(scene, ray, rh);
    if (!hit) {
      out.radiance = scene.background;
      return out;
    }
    if (&scene == plainScene_) {
      // The frame of shadeHit and the object's albedo, without a shading context; the hit
      // stays here, so that a mesh's (inline) surfaceHit computes only what is read of it.
      const SceneObject& object = scene.objects[rh.geomId];
      SurfaceHit surface = surfaceHitOf(object, ray, rh);
      const Color& albedo = albedo_[rh.geomId];
      return {albedo, 1.0f, albedo, shadingFrame(object, surface, ray).n, scene.camera->depth(surface.p)};
    }
    ShadedHit shaded = shadeHit(scene, ray, camera.differential, rh);
    Color albedo = shaded.object->material->diffuse(shaded.sc);
    return {albedo, 1.0f, albedo, shaded.sc.n, scene.camera->depth(shaded.hit.p)};
  }

 private:
  const Scene* plainScene_ = nullptr;  // the texture-free scene prepared for, if any
  std::vector<Color> albedo_;          // its objects' diffuse reflectance, by geometry id
};

}  // namespace

LANCER_REGISTER_TYPE(Integrator, "aov", [](const Params& p, BuildContext&) -> std::unique_ptr<Integrator> {
  return std::make_unique<AovIntegrator>(p);
});

}  // namespace lancer
