// "whitted": the seed's recursive ray tracer (3.4.1, after Whitted 1980), walked with an
// explicit stack (see radiance()). Declared here so that an integrator that replaces only
// the light a surface sends (surfaceLight(): the radiosity bake) keeps the ray tree.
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
#pragma once
#include <cmath>
#include <vector>

#include "core/effects/core_effects.h"
#include "core/geometry/triangle_mesh.h"
#include "core/integrators/integrator.h"
#include "core/integrators/shading.h"
#include "core/integrators/shadow_rays.h"
#include "core/integrators/visibility.h"
#include "core/lights/environment_light.h"
#include "core/math/float_error.h"
#include "core/math/optics.h"

namespace lancer {

class WhittedIntegrator : public Integrator {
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

  bool takesTracedCameraRays() const override { return true; }

  CameraSample trace(const Scene& scene, const CameraRay& camera, SampleStream& samples,
                     RayCounters& counters) const override {
    CameraSample out;
    ++counters.camera;
    out.radiance = radiance(scene, camera, samples, counters, &out);
    return out;
  }

 private:
  // The ray tree is walked with an explicit stack rather than by recursion: a branch may
  // run max_depth segments deep (a mirror box, or glass with min_contribution 0), and at
  // max_depth 10,000 the recursion overflowed a worker thread's stack (issue 11). Each
  // vertex that waits for a child is a Node on the stack; its stage says which child it
  // tries next, or which one it waits for. The children are visited, and every sum formed,
  // in the order and association of the recursive form, so that images stay bit-identical.
  enum class Stage {
    Refraction,
    AfterRefraction,
    Reflection,
    AfterReflection,
    Transparency,
    AfterTransparency,
    Done
  };

  struct Node {
    ShadedHit s;
    RayDifferential differential;  // of the ray that reached this vertex
    Vec3f direction;               // that ray's, unit (the ray through a transparency goes on along it)
    Vec3f wt;                      // the refracted direction, once found
    float eta = 1;                 // and its relative index
    int depth = 1;
    Color weight, surfaceWeight, kr, kt, surface, result;
    float t = 0;
    Stage stage = Stage::Refraction;
  };

  // A ray to trace from a node, with its depth and weight.
  struct Branch {
    Ray ray;
    RayDifferential differential;
    int depth;
    Color weight;
  };

  // The radiance along a camera ray; firstHit receives the first hit's AOVs.
  Color radiance(const Scene& scene, const CameraRay& camera, SampleStream& samples, RayCounters& counters,
                 CameraSample* firstHit) const {
    // One stack per worker thread, kept between samples so that its memory is reused.
    thread_local std::vector<Node> stack;
    const size_t base = stack.size();
    Node node;
    Color value;
    bool done = start(scene, {camera.ray, camera.differential, 1, Color(1.f)}, samples, counters, firstHit,
                      node, value, &camera);
    for (;;) {
      if (!done) {  // node waits for a child: keep it, and start the child
        stack.push_back(std::move(node));
        Branch b = next(stack.back(), counters);
        done = start(scene, b, samples, counters, nullptr, node, value);
        continue;
      }
      if (stack.size() == base) return value;
      // A child's radiance is ready: its parent takes it and moves on to its next child.
      Node& parent = stack.back();
      switch (parent.stage) {
        case Stage::AfterRefraction:
          parent.surface += parent.kt * value;
          parent.stage = Stage::Reflection;
          break;
        case Stage::AfterReflection:
          parent.surface += parent.kr * value;
          parent.stage = Stage::Transparency;
          break;
        default:  // AfterTransparency
          parent.result += value * parent.t;
          parent.stage = Stage::Done;
          break;
      }
      if (nextChildDue(scene, parent)) {
        Branch b = next(parent, counters);
        done = start(scene, b, samples, counters, nullptr, node, value);
      } else {
        value = parent.result;
        stack.pop_back();
      }
    }
  }

  // Traces a branch and shades its vertex up to its first child. True when the vertex
  // needs no child (value is its radiance); false when `node` holds it, with a child due.
  // camera: the camera ray's, for the camera branch (its hit may be traced already).
  bool start(const Scene& scene, const Branch& b, SampleStream& samples, RayCounters& counters,
             CameraSample* firstHit, Node& node, Color& value, const CameraRay* camera = nullptr) const {
    Ray ray = b.ray;
    if (!isValidRay(ray)) {
      ++counters.invalid;
      value = Color(0.f);
      return true;
    }
    const Vec3f eye = ray.origin;  // before cut-outs move the ray on
    RayHit rh;
    if (!(camera ? intersectCameraRay(scene, *camera, ray, rh) : intersectSurface(scene, ray, rh))) {
      value = leaves(ray);
      return true;
    }
    node.s = shadeHit(scene, ray, b.differential, rh);
    const ShadedHit& s = node.s;
    const Material& m = *s.object->material;
    if (firstHit) {
      firstHit->alpha = 1;
      firstHit->albedo = m.diffuse(s.sc);
      firstHit->normal = s.sc.n;
      firstHit->depth = scene.camera->depth(s.hit.p);
    }

    node.result = Color(0.f);
    if (scene.effects.runs(effects::kEmission) && !isBlack(m.emission) && (s.sc.frontFace || m.twoSided))
      node.result += m.emission;
    if (b.depth >= settings.maxDepth) {  // the last segment sees emitters only
      value = node.result;
      return true;
    }

    // n_z from the unperturbed normal, as shadow rays see it.
    node.t = scene.effects.runs(effects::kTransparency)
                 ? m.transparency.at(dot(s.sc.texture.n, s.sc.wo), s.sc.texture)
                 : 0.0f;
    node.surface = surfaceLight(scene, s, eye, b.depth == 1 && scene.camera->isParallel(), samples, counters);

    node.surfaceWeight = b.weight * (1 - node.t);
    node.kr = node.kt = Color(0.f);
    if (scene.effects.runs(effects::kReflection) || scene.effects.runs(effects::kRefraction))
      m.whittedWeights(s.sc, node.kr, node.kt);
    if (!scene.effects.runs(effects::kReflection)) node.kr = Color(0.f);
    node.differential = b.differential;
    node.direction = normalize(ray.direction);
    node.depth = b.depth;
    node.weight = b.weight;
    node.stage = Stage::Refraction;
    if (nextChildDue(scene, node)) return false;
    value = node.result;
    return true;
  }

  // Whether a branch of this weight is traced: its largest channel reaches
  // min_contribution and is not zero (a zero weight adds exactly nothing; with
  // min_contribution 0, glass would otherwise run each branch on to max_depth after its
  // weight underflowed).
  bool worthTracing(const Color& w) const {
    float c = maxComponent(w);
    return c >= settings.minContribution && c > 0;
  }

  // Moves node on to its next child: true when one is due (its stage is then the child's
  // After* stage, and next() makes it); false when none is left, and node.result is the
  // vertex's radiance.
  bool nextChildDue(const Scene& scene, Node& node) const {
    for (;;) {
      switch (node.stage) {
        case Stage::Refraction:
          node.stage = Stage::Reflection;
          if (scene.effects.runs(effects::kRefraction) && !isBlack(node.kt)) {
            // Entering through the side of the geometric normal bends by 1 / ior.
            node.eta = node.s.sc.frontFace ? 1 / node.s.object->material->ior : node.s.object->material->ior;
            if (refractDirection(node.s.sc.wo, node.s.sc.n, node.eta, node.wt)) {
              if (worthTracing(node.surfaceWeight * node.kt)) {
                node.stage = Stage::AfterRefraction;
                return true;
              }
            } else {
              node.kr += node.kt;  // total internal reflection: the transmitted weight goes to the mirror ray
            }
          }
          break;
        case Stage::Reflection:
          node.stage = Stage::Transparency;
          if (!isBlack(node.kr) && worthTracing(node.surfaceWeight * node.kr)) {
            node.stage = Stage::AfterReflection;
            return true;
          }
          break;
        case Stage::Transparency:
          node.result += node.surface * (1 - node.t);
          node.stage = Stage::Done;
          if (node.t > 0 && worthTracing(node.weight * node.t)) {
            node.stage = Stage::AfterTransparency;
            return true;
          }
          return false;
        default:
          return false;
      }
    }
  }

  // The child that nextChildDue() found due, counted.
  static Branch next(const Node& node, RayCounters& counters) {
    const ShadedHit& s = node.s;
    switch (node.stage) {
      case Stage::AfterRefraction:
        ++counters.refraction;
        return {spawn(s.hit, node.wt), refractDifferential(s, node.differential, node.wt, node.eta),
                node.depth + 1, node.surfaceWeight * node.kt};
      case Stage::AfterReflection: {
        ++counters.reflection;
        Vec3f wr = reflectDirection(s.sc.wo, s.sc.n);
        return {spawn(s.hit, wr), reflectDifferential(s, node.differential, wr), node.depth + 1,
                node.surfaceWeight * node.kr};
      }
      default:  // AfterTransparency
        ++counters.transparency;
        return {spawn(s.hit, node.direction), node.differential, node.depth + 1, node.weight * node.t};
    }
  }

  static Ray spawn(const SurfaceHit& hit, const Vec3f& direction) {
    Ray r;
    r.origin = offsetRayOrigin(hit.p, hit.pError, hit.ng, direction);
    r.direction = direction;
    r.mask = kSecondaryRayMask;
    return r;
  }

 protected:
  // The light a vertex's surface sends towards the eye before the kr, kt and transparency
  // branches: direct light from every light and the ambient term. An integrator that
  // knows this light otherwise (the baked radiosity of plugin radiosity) overrides it and
  // keeps the rest of the ray tree.
  virtual Color surfaceLight(const Scene& scene, const ShadedHit& s, const Vec3f& eye, bool eyeAtInfinity,
                             SampleStream& samples, RayCounters& counters) const {
    Color c = directLight(scene, s, eye, eyeAtInfinity, samples, counters);
    if (scene.effects.runs(effects::kAmbient)) c += s.object->material->diffuse(s.sc) * ambient_;
    return c;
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
    return lightsThrough(
        scene, sc, p, pError, ng, m, [&m](const ShadingContext& c, const Vec3f& wi) { return m.brdf(c, wi); },
        samples, counters);
  }

  // Direct light from every light through `brdf(sc, wi)` (the material's own, or a part of
  // it: the radiosity integrator's highlights), with whitted's hemisphere tests, bump
  // shadowing and shadow rays.
  template <typename Brdf>
  Color lightsThrough(const Scene& scene, const ShadingContext& sc, const Vec3f& p, const Vec3f& pError,
                      const Vec3f& ng, const Material& m, const Brdf& brdf, SampleStream& samples,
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
        // Fibres scatter all around (Material::fiber).
        if (m.fiber)
          cosTheta = std::abs(cosTheta);
        else if (cosTheta <= 0 || dot(ng, ls.wi) <= 0)
          continue;
        Color f = brdf(sc, ls.wi);
        if (isBlack(f)) continue;
        Color contribution = f * ls.value * (cosTheta * bumpShadowing(sc, ls.wi));
        if (scene.shadowRays[i]) {
          float visibility = lightTransmittance(scene, light, p, pError, ng, ls, counters);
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

 private:
  Color ambient_;
  Color background_;
  std::vector<const EnvironmentLight*> environments_;
};

}  // namespace lancer
