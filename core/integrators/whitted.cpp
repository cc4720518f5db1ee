// "whitted": the seed's recursive ray tracer (3.4.1, after Whitted 1980).
//
// At each hit: emission, direct light from every light (a shadow ray per light sample
// unless the light has shadows: false; area lights sampled), the ambient term kd * I_a,
// then a reflected ray if kr > 0 and a refracted ray if kt > 0:
//   I = I_a + I_d + I_s + kr R + kt T
// A `transparency` t blends the surface with what lies behind it:
//   I = t I_behind + (1 - t) I_surface.
// A branch stops, exactly by the contract's four rules, when it leaves the scene, hits a
// surface with kr = kt = 0 (and no transparency), when its weight (the product of the kr,
// kt, t and 1 - t factors from the camera, largest channel) falls below min_contribution,
// or when max_depth segments (camera ray included) have been traced. The last segment
// sees emitters only, as with max_depth 1.
#include <cmath>

#include "core/effects/core_effects.h"
#include "core/geometry/triangle_mesh.h"
#include "core/integrators/integrator.h"
#include "core/integrators/shading.h"
#include "core/integrators/shadow_rays.h"
#include "core/integrators/visibility.h"
#include "core/lights/environment_light.h"
#include "core/math/float_error.h"
#include "core/math/optics.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"

namespace lancer {

namespace {

class WhittedIntegrator final : public Integrator {
 public:
  explicit WhittedIntegrator(const Params& params) { readCommon(params); }

  void declareEffects(EffectsBuilder& b, const Scene&) const override {
    for (const char* e : {"direct_lighting", "area_light_sampling", "ambient", "reflection", "refraction",
                          "transparency", "emission", "gouraud_vertex_lighting", "environment"})
      b.handle(e);
    declareSecondaryRays(
        b, {"direct_lighting", "area_light_sampling", "reflection", "refraction", "transparency"});
    b.block("media", "under whitted, media count as vacuum");
  }

  void prepare(const Scene& scene) override {
    ambient_ = Color(0.f);
    for (const auto& light : scene.lights) ambient_ += light->ambient();
    environments_ = environmentLights(scene.lights);
    background_ = scene.background;
  }

  CameraSample trace(const Scene& scene, const Ray& ray, const RayDifferential& differential,
                     SampleStream& samples, RayCounters& counters) const override {
    CameraSample out;
    ++counters.camera;
    out.radiance = radiance(scene, ray, differential, 1, Color(1.f), samples, counters, &out);
    return out;
  }

 private:
  // differential: of `ray` (the camera's, carried through mirrors and refractions;
  // invalid when unknown).
  Color radiance(const Scene& scene, Ray ray, const RayDifferential& differential, int depth,
                 const Color& weight, SampleStream& samples, RayCounters& counters,
                 CameraSample* firstHit) const {
    if (!isValidRay(ray)) {
      ++counters.invalid;
      return Color(0.f);
    }
    const Vec3f eye = ray.origin;  // before cut-outs move the ray on
    RayHit rh;
    if (!intersectSurface(scene, ray, rh)) return leaves(ray);
    ShadedHit s = shadeHit(scene, ray, differential, rh);
    const Material& m = *s.object->material;
    if (firstHit) {
      firstHit->alpha = 1;
      firstHit->albedo = m.diffuse(s.sc);
      firstHit->normal = s.sc.n;
      firstHit->depth = scene.camera->depth(s.hit.p);
    }

    Color result(0.f);
    if (scene.effects.runs(effects::kEmission) && !isBlack(m.emission) && (s.sc.frontFace || m.twoSided))
      result += m.emission;
    if (depth >= settings.maxDepth) return result;  // the last segment sees emitters only

    // n_z from the unperturbed normal, as shadow rays see it.
    float t = scene.effects.runs(effects::kTransparency)
                  ? m.transparency.at(dot(s.sc.texture.n, s.sc.wo), s.sc.texture)
                  : 0.0f;
    Color surface = directLight(scene, s, eye, depth == 1 && scene.camera->isParallel(), samples, counters);
    if (scene.effects.runs(effects::kAmbient)) surface += m.diffuse(s.sc) * ambient_;

    Color surfaceWeight = weight * (1 - t);
    Color kr(0.f), kt(0.f);
    if (scene.effects.runs(effects::kReflection) || scene.effects.runs(effects::kRefraction))
      m.whittedWeights(s.sc, kr, kt);
    if (!scene.effects.runs(effects::kReflection)) kr = Color(0.f);
    if (scene.effects.runs(effects::kRefraction)) {
      if (!isBlack(kt)) {
        // Entering through the side of the geometric normal bends by 1 / ior.
        float eta = s.sc.frontFace ? 1 / m.ior : m.ior;
        Vec3f wt;
        if (refractDirection(s.sc.wo, s.sc.n, eta, wt)) {
          Color w = surfaceWeight * kt;
          if (maxComponent(w) >= settings.minContribution) {
            ++counters.refraction;
            surface += kt * radiance(scene, spawn(s.hit, wt), refractDifferential(s, differential, wt, eta),
                                     depth + 1, w, samples, counters, nullptr);
          }
        } else {
          kr += kt;  // total internal reflection: the transmitted weight goes to the mirror ray
        }
      }
    }
    if (!isBlack(kr)) {
      Color w = surfaceWeight * kr;
      if (maxComponent(w) >= settings.minContribution) {
        ++counters.reflection;
        Vec3f wr = reflectDirection(s.sc.wo, s.sc.n);
        surface += kr * radiance(scene, spawn(s.hit, wr), reflectDifferential(s, differential, wr), depth + 1,
                                 w, samples, counters, nullptr);
      }
    }
    result += surface * (1 - t);

    if (t > 0 && maxComponent(weight * t) >= settings.minContribution) {
      ++counters.transparency;
      Vec3f d = normalize(ray.direction);
      result +=
          radiance(scene, spawn(s.hit, d), differential, depth + 1, weight * t, samples, counters, nullptr) *
          t;
    }
    return result;
  }

  static Ray spawn(const SurfaceHit& hit, const Vec3f& direction) {
    Ray r;
    r.origin = offsetRayOrigin(hit.p, hit.pError, hit.ng, direction);
    r.direction = direction;
    r.mask = kSecondaryRayMask;
    return r;
  }

  // eyeAtInfinity: the ray comes from a parallel camera, so every vertex sees the eye
  // along the same direction rather than towards the ray's own origin.
  Color directLight(const Scene& scene, const ShadedHit& s, const Vec3f& eye, bool eyeAtInfinity,
                    SampleStream& samples, RayCounters& counters) const {
    // A perturbed normal has no per-vertex value: bumped Gouraud meshes are lit per hit.
    const TriangleMesh* mesh =
        s.object->shading == ShadingMode::Gouraud && !s.sc.bumped ? s.object->shape->triangleMesh() : nullptr;
    if (!mesh)
      return directLightAt(scene, s.sc, s.hit.p, s.hit.pError, s.sc.ng, *s.object->material, samples,
                           counters);
    // Gouraud (seed 3.2.3.3): light the triangle's three vertices, with their own
    // normals and shadow tests, and interpolate the intensities.
    const uint32_t* tri = mesh->triangle(s.hit.primId);
    float b[3] = {1 - s.hit.barycentric.x - s.hit.barycentric.y, s.hit.barycentric.x, s.hit.barycentric.y};
    Color sum(0.f);
    for (int k = 0; k < 3; ++k) {
      Vec3f pv = mesh->position(tri[k]);
      ShadingContext vc = s.sc;
      vc.p = pv;
      vc.wo = eyeAtInfinity ? s.sc.wo : normalize(eye - pv);
      vc.n = faceForward(mesh->normal(tri[k]), s.sc.ng);
      if (isBlack(vc.n)) vc.n = s.sc.ng;
      sum += directLightAt(scene, vc, pv, mesh->vertexError(tri[k]), s.sc.ng, *s.object->material, samples,
                           counters) *
             b[k];
    }
    return sum;
  }

  Color directLightAt(const Scene& scene, const ShadingContext& sc, const Vec3f& p, const Vec3f& pError,
                      const Vec3f& ng, const Material& m, SampleStream& samples,
                      RayCounters& counters) const {
    Color total(0.f);
    for (size_t i = 0; i < scene.lights.size(); ++i) {
      const Light& light = *scene.lights[i];
      if (light.isAmbient()) continue;
      int n = light.sampleCount();
      Color sum(0.f);
      for (int k = 0; k < n; ++k) {
        LightSample ls;
        if (!light.sample(p, samples, ls)) continue;
        float cosTheta = dot(sc.n, ls.wi);
        // Lit only when both the shading and the geometric normal face the light: no
        // light leaks through a surface whose interpolated normal leans over the terminator.
        if (cosTheta <= 0 || dot(ng, ls.wi) <= 0) continue;
        Color f = m.brdf(sc, ls.wi);
        if (isBlack(f)) continue;
        Color contribution = f * ls.value * (cosTheta * bumpShadowing(sc, ls.wi));
        if (scene.shadowRays[i]) {
          float visibility = shadowTransmittance(scene, p, pError, ng, ls, counters);
          if (visibility == 0) continue;
          contribution *= visibility;
        }
        sum += contribution;
      }
      total += sum / float(n);
    }
    return total;
  }

  // A ray that leaves the scene sees the environment lights, or else the background.
  Color leaves(const Ray& ray) const {
    if (environments_.empty()) return background_;
    Color sum(0.f);
    Vec3f d = normalize(ray.direction);
    for (const EnvironmentLight* e : environments_) sum += e->eval(d);
    return sum;
  }

  Color ambient_;
  Color background_;
  std::vector<const EnvironmentLight*> environments_;
};

}  // namespace

LANCER_REGISTER_TYPE(Integrator, "whitted",
                     [](const Params& p, BuildContext&) -> std::unique_ptr<Integrator> {
                       return std::make_unique<WhittedIntegrator>(p);
                     });

}  // namespace lancer
