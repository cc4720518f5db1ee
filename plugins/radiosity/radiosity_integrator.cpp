// The integrator "radiosity": shows the bake of a "radiosity" pass, with Whitted's ray tree
// on top (seed 3.5.1: the bake is view-independent; the view-dependent part is traced).
//
//   "integrator": {"type": "radiosity", "max_depth": 8},
//   "passes": [{"type": "radiosity"}]
//
// At a baked surface the light sent towards the eye is the baked radiance B / pi (the
// exitance of a Lambertian surface, B - E of it reflected: emitters show their emission
// as under whitted), plus the lights' specular highlights: the part of the material's BRDF
// above its Lambertian kd / pi, lit with shadow rays. The diffuse direct light is not
// added again: it is in the bake. Mirror and refraction rays (kr, kt, dielectrics) and
// transparency follow Whitted exactly (core/integrators/whitted.h). Surfaces the bake does
// not hold (spheres, quadrics, glass, instances, and the back of one-sided patches) are
// shaded as whitted shades them.
#include <functional>
#include <map>

#include "core/error.h"
#include "core/integrators/whitted.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "plugins/radiosity/bake.h"

namespace lancer::radiosity {
namespace {

// Whether a material's BRDF is its Lambertian kd / pi alone (diffuse): then it has no
// highlight to add. Probed at a few direction pairs in a frame with n = z.
bool lambertianOnly(const Material& m) {
  ShadingContext sc;
  sc.n = sc.ng = sc.texture.n = Vec3f(0, 0, 1);
  const Vec3f dirs[] = {normalize(Vec3f(0, 0, 1)), normalize(Vec3f(0.5f, 0.1f, 1)),
                        normalize(Vec3f(-0.7f, 0.3f, 0.4f)), normalize(Vec3f(0.2f, -0.9f, 0.15f))};
  for (const Vec3f& wo : dirs) {
    sc.wo = wo;
    Color kd = m.diffuse(sc) * kInvPi;
    for (const Vec3f& wi : dirs) {
      Color f = m.brdf(sc, wi);
      if (maxComponent(abs(f - kd)) > 1e-6f * (1 + maxComponent(kd))) return false;
    }
  }
  return true;
}

class RadiosityIntegrator final : public WhittedIntegrator {
 public:
  explicit RadiosityIntegrator(const Params& p) : WhittedIntegrator(p) {}

  void declareEffects(EffectsBuilder& b, const Scene& scene) const override {
    bool listed = false;
    for (const auto& pass : scene.passes) listed = listed || pass->type == "radiosity";
    if (!listed)
      throw Error(scene.name +
                  ": integrator.type: the 'radiosity' integrator shows a radiosity bake: add "
                  "{\"type\": \"radiosity\"} to \"passes\"");
    WhittedIntegrator::declareEffects(b, scene);
    b.handle("radiosity");
  }

  void prepare(const Scene& scene) override {
    WhittedIntegrator::prepare(scene);
    bake_ = nullptr;
    for (const auto& pass : scene.passes)
      if (pass->type == "radiosity" && !bake_) bake_ = scene.passResults.find<RadiosityBake>(pass->name);
    if (!bake_) throw Error(scene.name + ": the radiosity pass produced no bake");
    // Per top-level object (the ones a bake holds): whether its material has a highlight.
    std::map<const Material*, bool> probed;
    highlights_.assign(scene.objects.size(), 0);
    for (size_t o = 0; o < scene.objects.size(); ++o) {
      const Material* m = scene.objects[o].material;
      if (!m) continue;
      auto [it, fresh] = probed.try_emplace(m, false);
      if (fresh) it->second = !lambertianOnly(*m);
      highlights_[o] = it->second;
    }
  }

 protected:
  Color surfaceLight(const Scene& scene, const ShadedHit& s, const Vec3f& eye, bool eyeAtInfinity,
                     SampleStream& samples, RayCounters& counters) const override {
    // Only top-level objects are baked; an instance's objects live in their own array.
    const SceneObject* first = scene.objects.data();
    const bool topLevel = !std::less<const SceneObject*>()(s.object, first) &&
                          std::less<const SceneObject*>()(s.object, first + scene.objects.size());
    const size_t object = topLevel ? size_t(s.object - first) : 0;
    Color reflected;
    if (!topLevel || !bake_->lookup(uint32_t(object), s.hit.primId, s.hit.barycentric.x, s.hit.barycentric.y,
                                    s.sc.frontFace, reflected))
      return WhittedIntegrator::surfaceLight(scene, s, eye, eyeAtInfinity, samples, counters);
    Color c = reflected * kInvPi;
    if (highlights_[object]) {
      // The BRDF's part above kd / pi, lit by every light as whitted lights a hit.
      const Material& m = *s.object->material;
      const Color kd = m.diffuse(s.sc) * kInvPi;
      c += lightsThrough(
          scene, s.sc, s.hit.p, s.hit.pError, s.sc.ng, m,
          [&m, kd](const ShadingContext& sc, const Vec3f& wi) {
            return max(m.brdf(sc, wi) - kd, Color(0.f));
          },
          samples, counters);
    }
    return c;
  }

 private:
  const RadiosityBake* bake_ = nullptr;
  std::vector<uint8_t> highlights_;  // by object (geometry id)
};

}  // namespace
}  // namespace lancer::radiosity

LANCER_REGISTER_TYPE(Integrator, "radiosity", [](const lancer::Params& p, lancer::BuildContext&) {
  return std::unique_ptr<lancer::Integrator>(std::make_unique<lancer::radiosity::RadiosityIntegrator>(p));
});
