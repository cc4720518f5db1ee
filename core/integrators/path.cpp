// "path": unbiased path tracing (Kajiya 1986) with next-event estimation and multiple
// importance sampling (Veach 1997, power heuristic), Russian roulette after depth 3.
//
// At each surface: its emission (MIS-weighted against the light sampling of the vertex
// before, unless that vertex was a delta lobe or the camera); then, while segments remain,
// one light sample (a light chosen uniformly among the scene's lights and environments,
// a shadow ray; MIS-weighted against BSDF sampling for area lights and environments, full
// weight for point, spot and directional lights), and one BSDF sample that continues the
// path. Rays that leave the scene see the environment lights, MIS-weighted likewise.
//
// max_depth counts segments, the camera ray included, as Mitsuba does: 1 shows emitters
// seen directly, 2 adds direct light (light samples from the first hit and BSDF rays that
// reach an emitter), and so on. Shadow rays do not count.
//
// The contract's other lights under path:
//   ambient     a constant environment of that radiance that camera rays do not see;
//   background  when no environment light is present, the radiance of every ray that
//               leaves the scene: a constant environment (sampled as one) that camera
//               rays do see;
//   transparency  a null event: the path continues straight on with probability t and
//               scatters with probability 1 - t; it counts no segment (at most 64 in a row)
//               and shadow rays pass such surfaces attenuated by t, as under whitted.
// Russian roulette: from the 4th segment on, a path continues with probability
// q = min(0.95, max(throughput * eta^2)); and at any depth, a path whose throughput (largest
// channel) falls below min_contribution continues with probability throughput /
// min_contribution. Both divide the throughput by q, so neither adds bias.
//
// Media (docs/path_tracing.md, "Participating media"), when the analysis runs them: a ray
// carries the medium it travels in (the camera's, then whatever the surfaces it crosses
// lead into: `interior` when it enters an object that is a medium transition, `exterior`
// when it leaves; other surfaces keep it). Each segment in a medium is a free flight by
// null-collision tracking against the medium's majorant (core/media/tracking.h): either it
// reaches the surface, its throughput weighted by the tracking, or it scatters at a point
// of the medium, which is a vertex like a surface hit: it counts as a bounce for max_depth
// (as Mitsuba's volpath), draws one light sample (phase function times light, the shadow
// ray multiplying in each medium's transmittance by residual ratio tracking, MIS against
// phase sampling) and continues in a direction drawn from the phase function (weight 1).
// Null surfaces ("material": "null") are crossed without a vertex or a segment. The loop
// is compiled twice (tracePath<kMedia>): scenes without media run the copy without any
// medium code, inlined into trace(), chosen once per camera sample.
#include <cmath>
#include <limits>

#include "core/effects/core_effects.h"
#include "core/effects/effects.h"
#include "core/integrators/integrator.h"
#include "core/integrators/shading.h"
#include "core/integrators/shadow_rays.h"
#include "core/integrators/visibility.h"
#include "core/lights/area_light.h"
#include "core/lights/environment_light.h"
#include "core/math/float_error.h"
#include "core/media/tracking.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/sampling/warps.h"

namespace lancer {

namespace {

class PathIntegrator final : public Integrator {
 public:
  explicit PathIntegrator(const Params& params) { readCommon(params); }

  void declareEffects(EffectsBuilder& b, const Scene& scene) const override {
    for (const char* e : {"direct_lighting", "area_light_sampling", "ambient", "reflection", "refraction",
                          "transparency", "emission", "environment", "next_event_estimation",
                          "indirect_lighting", "russian_roulette", "media"})
      b.handle(e);
    bool secondary =
        declareSecondaryRays(b, {"direct_lighting", "area_light_sampling", "reflection", "refraction",
                                 "transparency", "next_event_estimation", "indirect_lighting"});
    b.block("gouraud_vertex_lighting",
            "the path integrator shades every hit (gouraud meshes are shaded as phong)");
    bool environments = false;
    for (const auto& light : scene.lights) environments = environments || light->isEnvironment();
    if (environments) b.request("direct_lighting", "environment lights are sampled by next-event estimation");
    bool background = !isBlack(scene.background) && !environments;
    if (background)
      b.request("environment", "under path the background is a constant environment lighting the scene");
    if (secondary && (!scene.lights.empty() || background))
      b.request("next_event_estimation",
                "one light sample per vertex, MIS (power heuristic) with BSDF sampling");
    std::string depth = "max_depth " + std::to_string(settings.maxDepth);
    b.request("indirect_lighting", depth + ": BSDF-sampled paths");
    if (settings.maxDepth < 3) b.block("indirect_lighting", depth + " stops at direct light");
    b.request("russian_roulette", "from the 4th segment on, and below min_contribution (unbiased)");
    if (settings.maxDepth <= 3) b.block("russian_roulette", "max_depth <= 3: every path runs to its end");
  }

  void prepare(const Scene& scene) override {
    entries_.clear();
    objectLight_.assign(scene.objects.size(), -1);
    envs_ = environmentLights(scene.lights);
    Color ambient(0.f);
    for (size_t i = 0; i < scene.lights.size(); ++i) {
      const Light& light = *scene.lights[i];
      if (light.isAmbient()) {
        ambient += light.ambient();
        continue;
      }
      Entry e;
      e.light = &light;
      e.shadowTest = i < scene.shadowRays.size() ? scene.shadowRays[i] : light.shadows;
      e.mis = light.shadows;
      if (auto* env = dynamic_cast<const EnvironmentLight*>(&light)) {
        if (env->isBlack()) continue;
        e.env = env;
      } else if (auto* area = dynamic_cast<const AreaLight*>(&light)) {
        e.area = area;
        e.areaInv = area->shape()->area() > 0 ? 1 / area->shape()->area() : 0.0f;
      }
      entries_.push_back(e);
    }
    // The constant environments: ambient (hidden from the camera) and the background
    // (when there is no environment light), sampled as one light.
    background_ = envs_.empty() ? scene.background : Color(0.f);
    constantAll_ = background_ + ambient;
    constant_.reset();
    if (!isBlack(constantAll_)) {
      constant_ = std::make_unique<EnvironmentLight>(constantAll_);
      Entry e;
      e.light = constant_.get();
      e.env = constant_.get();
      e.constant = true;
      e.shadowTest = true;
      entries_.push_back(e);
    }
    for (size_t k = 0; k < entries_.size(); ++k) {
      if (!entries_[k].area) continue;
      for (const SceneObject& o : scene.objects)
        if (o.shape.get() == entries_[k].area->shape()) objectLight_[o.geomId] = int(k);
    }
    selectPdf_ = entries_.empty() ? 0.0f : 1.0f / float(entries_.size());
    media_ = scene.effects.runs(effects::kMedia);
  }

  bool takesTracedCameraRays() const override { return true; }

  CameraSample trace(const Scene& scene, const CameraRay& camera, SampleStream& samples,
                     RayCounters& counters) const override {
    if (media_) return traceInMedia(scene, camera, samples, counters);
    return tracePath<false>(scene, camera, samples, counters);  // inlined here
  }

 private:
  // Boundaries (null surfaces) a path crosses in a row before it is dropped.
  static constexpr int kMaxCrossings = 256;

  [[gnu::noinline]] CameraSample traceInMedia(const Scene& scene, const CameraRay& camera,
                                              SampleStream& samples, RayCounters& counters) const {
    return tracePath<true>(scene, camera, samples, counters);
  }

  template <bool kMedia>
  [[gnu::always_inline]] inline CameraSample tracePath(const Scene& scene, const CameraRay& camera,
                                                       SampleStream& samples, RayCounters& counters) const {
    CameraSample out;
    ++counters.camera;
    Color result(0.f), beta(1.f);
    float etaProduct = 1;
    Ray ray = camera.ray;
    if constexpr (kMedia) ray.medium = scene.cameraMedium;
    // Kept through delta lobes (mirrors, refraction) and null events; a rough or diffuse
    // bounce spreads the footprint beyond what differentials describe: point lookups.
    RayDifferential differential = camera.differential;
    int depth = 1;          // segments traced so far, the current one included
    bool prevDelta = true;  // the camera, or a delta lobe: emitters count fully
    float prevPdf = 0;
    Vec3f prevP;
    int nulls = 0;
    [[maybe_unused]] int crossings = 0;
    bool firstHit = true;

    for (;;) {
      if (!isValidRay(ray)) {
        ++counters.invalid;
        break;
      }
      RayHit rh;
      // Camera rays may come unnormalised; every later direction is unit already.
      Vec3f dir = depth == 1 && nulls == 0 ? normalize(ray.direction) : ray.direction;
      bool found;
      if constexpr (kMedia) {
        const Vec3f start = ray.origin;
        // stops at null surfaces
        found = depth == 1 && nulls == 0 && crossings == 0 ? intersectCameraRay(scene, camera, ray, rh, true)
                                                           : intersectSurfaceOrBoundary(scene, ray, rh);
        if (const Medium* medium = scene.medium(ray.medium)) {
          // The free flight up to the surface (cut-outs skipped on the way move the ray on).
          float tEnd = found ? length(ray.origin + ray.direction * rh.t - start)
                             : std::numeric_limits<float>::infinity();
          MediumScattering ms;
          if (sampleFreeFlight(*medium, start, dir, tEnd, samples, beta, result, ms)) {
            // A scattering event: a vertex of the path.
            if (depth >= settings.maxDepth) break;
            const PhaseFunction& phase = medium->phase();
            const Vec3f wo = -dir;
            if (!entries_.empty()) {
              float pick = samples.next1D();
              const Entry& e = entries_[std::min(entries_.size() - 1, size_t(pick * float(entries_.size())))];
              result += beta * directLightInMedium(scene, e, phase, ms.p, wo, ray.medium, samples, counters);
            }
            PhaseSample ps;
            if (!phase.sample(wo, samples.next2D(), ps)) break;
            beta *= ps.value / ps.pdf;
            prevDelta = false;
            prevPdf = ps.pdf;
            prevP = ms.p;
            ++depth;
            nulls = crossings = 0;
            ++counters.medium;
            if (!survivesRoulette(beta, etaProduct, depth, samples)) break;
            const MediumId current = ray.medium;
            ray = Ray();
            ray.origin = ms.p;
            ray.direction = ps.wi;
            ray.mask = kSecondaryRayMask;
            ray.medium = current;
            differential.valid = false;
            continue;
          }
          if (isBlack(beta)) break;
        }
        if (found && scene.objectOf(rh).material->nullSurface) {
          // A medium boundary: crossed without a vertex, no segment counted.
          if (++crossings > kMaxCrossings) break;
          const SceneObject& boundary = scene.objectOf(rh);
          SurfaceHit bh = boundary.shape->surfaceHit(ray, rh);
          const MediumId next = boundary.crossedMedium(dot(bh.ng, dir) < 0, ray.medium);
          ray = spawn(bh, dir);
          ray.medium = next;
          continue;
        }
      } else {
        found = depth == 1 && nulls == 0 ? intersectCameraRay(scene, camera, ray, rh)
                                         : intersectSurface(scene, ray, rh);
      }
      if (!found) {
        result += beta * escaped(dir, depth == 1, prevDelta, prevPdf);
        break;
      }
      ShadedHit shaded = shadeHit(scene, ray, differential, rh);
      const SurfaceHit& hit = shaded.hit;
      const ShadingContext& sc = shaded.sc;
      const Vec3f& ns = sc.n;
      const Vec3f& wo = sc.wo;
      bool frontFace = sc.frontFace;
      const Material& m = *shaded.object->material;
      if (firstHit) {
        firstHit = false;
        out.alpha = 1;
        out.albedo = m.albedo(sc);
        out.normal = ns;
        out.depth = scene.camera->depth(hit.p);
      }

      // Transparency: continue straight on with probability t (a null event).
      if (scene.effects.runs(effects::kTransparency) && m.transparency.enabled() && nulls < 64) {
        float t = m.transparency.at(dot(sc.texture.n, wo), sc.texture);  // unperturbed, as shadow rays
        if (t > 0 && samples.next1D() < t) {
          ++nulls;
          ++counters.transparency;
          [[maybe_unused]] const MediumId current = ray.medium;
          ray = spawn(hit, dir);
          if constexpr (kMedia) ray.medium = shaded.object->crossedMedium(frontFace, current);
          continue;
        }
      }
      nulls = 0;
      if constexpr (kMedia) crossings = 0;

      // Emission, MIS-weighted against the light sample of the vertex before.
      if (!isBlack(m.emission) && (frontFace || m.twoSided)) {
        float w = 1;
        if (!prevDelta) {
          int k = objectLight_[rh.geomId];
          if (k < 0 || !entries_[size_t(k)].mis) {
            w = k < 0 ? 1.0f : 0.0f;
          } else {
            float d2 = lengthSquared(hit.p - prevP);
            float cosLight = std::abs(dot(hit.ng, dir));
            float lightPdf = cosLight > 0 ? selectPdf_ * entries_[size_t(k)].areaInv * d2 / cosLight : 0.0f;
            w = powerHeuristic(prevPdf, lightPdf);
          }
        }
        result += beta * m.emission * w;
      }
      if (depth >= settings.maxDepth) break;

      // Next-event estimation: one light, chosen uniformly.
      if (!entries_.empty() && m.hasSmoothLobes(sc)) {
        float pick = samples.next1D();
        const Entry& e = entries_[std::min(entries_.size() - 1, size_t(pick * float(entries_.size())))];
        result += beta * directLight<kMedia>(scene, e, m, shaded, ray.medium, samples, counters);
      }

      // BSDF sampling continues the path.
      float uLobe = samples.next1D();
      Vec2f u = samples.next2D();
      BsdfSample bs;
      if (!m.sample(sc, uLobe, u, bs)) break;
      if (!bs.delta && !bs.transmission) bs.weight *= bumpShadowing(sc, bs.wi);
      if (!isFinite(bs.weight) || isBlack(bs.weight)) break;
      beta *= bs.weight;
      etaProduct *= bs.etaScale;
      prevDelta = bs.delta;
      prevPdf = bs.pdf;
      prevP = hit.p;
      ++depth;
      if (bs.transmission)
        ++counters.refraction;
      else
        ++counters.reflection;

      if (!survivesRoulette(beta, etaProduct, depth, samples)) break;
      [[maybe_unused]] const MediumId current = ray.medium;
      ray = spawn(hit, bs.wi);
      if constexpr (kMedia)
        ray.medium = bs.transmission ? shaded.object->crossedMedium(frontFace, current) : current;
      if (!bs.delta)
        differential.valid = false;
      else if (bs.transmission)
        differential = refractDifferential(shaded, differential, bs.wi, frontFace ? 1 / m.ior : m.ior);
      else
        differential = reflectDifferential(shaded, differential, bs.wi);
    }
    out.radiance = result;
    return out;
  }

  // Russian roulette (unbiased): from the 4th segment on, and below min_contribution.
  // False: the path ends; otherwise beta is divided by the survival probability.
  bool survivesRoulette(Color& beta, float etaProduct, int depth, SampleStream& samples) const {
    float throughput = maxComponent(beta) * etaProduct;
    float q = 1;
    if (depth > 3) q = std::min(0.95f, throughput);
    if (throughput < settings.minContribution) q = std::min(q, throughput / settings.minContribution);
    if (q < 1) {
      if (!(q > 0) || samples.next1D() >= q) return false;
      beta = beta / q;
    }
    return true;
  }

  struct Entry {
    const Light* light = nullptr;
    const EnvironmentLight* env = nullptr;
    const AreaLight* area = nullptr;
    float areaInv = 0;
    bool constant = false;  // the ambient + background environment: camera rays see only the background
    bool shadowTest = true;
    bool mis = true;  // false for lights with shadows: false (light sampling alone)
  };

  static Ray spawn(const SurfaceHit& hit, const Vec3f& direction) {
    Ray r;
    r.origin = offsetRayOrigin(hit.p, hit.pError, hit.ng, direction);
    r.direction = direction;
    r.mask = kSecondaryRayMask;
    return r;
  }

  // What a ray that leaves the scene sees, MIS-weighted against light sampling.
  Color escaped(const Vec3f& d, bool cameraRay, bool prevDelta, float prevPdf) const {
    Color sum(0.f);
    for (const Entry& e : entries_) {
      if (!e.env) continue;
      Color le = e.constant ? (cameraRay ? background_ : constantAll_) : e.env->eval(d);
      if (isBlack(le)) continue;
      float w = 1;
      if (!prevDelta) w = e.mis ? powerHeuristic(prevPdf, selectPdf_ * e.env->pdf(d)) : 0.0f;
      sum += le * w;
    }
    return sum;
  }

  // One sample of light e seen from p; lightPdf its density in solid angle (0 for delta lights).
  static bool sampleLight(const Entry& e, const Vec3f& p, SampleStream& samples, LightSample& ls,
                          float& lightPdf) {
    if (e.env) {
      Vec2f u = samples.next2D();
      if (!e.env->sampleDirection(u, ls.wi, ls.value, lightPdf)) return false;
      ls.atInfinity = true;
    } else {
      if (!e.light->sample(p, samples, ls)) return false;
      if (e.area) {
        float cosLight = std::abs(dot(ls.nLight, ls.wi));
        if (cosLight <= 0) return false;
        lightPdf = e.areaInv * ls.distance * ls.distance / cosLight;
      }
    }
    return true;
  }

  // medium: the one the arriving ray travels in (kMedia); a shadow ray through the surface
  // starts in the medium on its far side.
  template <bool kMedia>
  Color directLight(const Scene& scene, const Entry& e, const Material& m, const ShadedHit& shaded,
                    [[maybe_unused]] MediumId medium, SampleStream& samples, RayCounters& counters) const {
    const ShadingContext& sc = shaded.sc;
    const SurfaceHit& hit = shaded.hit;
    LightSample ls;
    float lightPdf = 0;  // solid angle; 0 for delta lights
    if (!sampleLight(e, hit.p, samples, ls, lightPdf)) return Color(0.f);
    // Reflection needs wi above both normals (no leaks over the terminator), as whitted;
    // transmission below both.
    float cosN = dot(sc.n, ls.wi), cosG = dot(sc.ng, ls.wi);
    if (cosN * cosG <= 0) return Color(0.f);
    Color f = m.eval(sc, ls.wi);
    if (isBlack(f)) return Color(0.f);
    Color c = f * ls.value * (std::abs(cosN) / selectPdf_);
    if (cosN > 0) c *= bumpShadowing(sc, ls.wi);
    if (lightPdf > 0 && e.mis) c *= powerHeuristic(selectPdf_ * lightPdf, m.pdf(sc, ls.wi));
    if (e.shadowTest) {
      if constexpr (kMedia) {
        MediumId start = cosG > 0 ? medium : shaded.object->crossedMedium(sc.frontFace, medium);
        Color transmittance = lightTransmittanceInMedia(scene, e.light, hit.p, hit.pError, hit.ng, ls, start,
                                                        samples, counters);
        if (isBlack(transmittance)) return Color(0.f);
        c *= transmittance;
      } else {
        float visibility = e.light
                               ? lightTransmittance(scene, *e.light, hit.p, hit.pError, hit.ng, ls, counters)
                               : shadowTransmittance(scene, hit.p, hit.pError, hit.ng, ls, counters);
        if (visibility == 0) return Color(0.f);
        c *= visibility;
      }
    }
    return c;
  }

  // The light sample of a scattering event at p in `medium` (wo towards where the path came
  // from): phase function times light, MIS-weighted against phase sampling.
  Color directLightInMedium(const Scene& scene, const Entry& e, const PhaseFunction& phase, const Vec3f& p,
                            const Vec3f& wo, MediumId medium, SampleStream& samples,
                            RayCounters& counters) const {
    LightSample ls;
    float lightPdf = 0;
    if (!sampleLight(e, p, samples, ls, lightPdf)) return Color(0.f);
    float f = phase.eval(wo, ls.wi);
    if (!(f > 0)) return Color(0.f);
    Color c = ls.value * (f / selectPdf_);
    if (lightPdf > 0 && e.mis) c *= powerHeuristic(selectPdf_ * lightPdf, phase.pdf(wo, ls.wi));
    if (e.shadowTest)
      c *=
          lightTransmittanceInMedia(scene, e.light, p, Vec3f(0.f), Vec3f(0.f), ls, medium, samples, counters);
    return c;
  }

  std::vector<Entry> entries_;
  std::vector<int> objectLight_;  // geometry id -> entry of its area light, or -1
  std::vector<const EnvironmentLight*> envs_;
  std::unique_ptr<EnvironmentLight> constant_;
  Color background_, constantAll_;
  float selectPdf_ = 0;
  bool media_ = false;  // the analysis runs media: tracePath<true>
};

}  // namespace

LANCER_REGISTER_TYPE(Integrator, "path", [](const Params& p, BuildContext&) -> std::unique_ptr<Integrator> {
  return std::make_unique<PathIntegrator>(p);
});

}  // namespace lancer
