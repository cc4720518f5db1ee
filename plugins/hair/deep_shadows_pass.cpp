// The shadow method "deep_shadows" and its pass "deep_shadows" (Lokovic and Veach 2000):
// a light with "shadow_method": "deep_shadows" requires a pass that renders its deep
// shadow map (deep_shadow_map.h) from the light with Embree, and then answers its shadow
// tests by looking the map up instead of tracing. docs/deep_shadows.md documents the keys.
//
//   {"type": "point", "position": [0, 4, 0], "intensity": 50,
//    "shadow_method": "deep_shadows",
//    "shadow_map": {"resolution": 256, "rays_per_texel": 16, "epsilon": 0.01, "filter": "bilinear"}}
//
// "bias" (optional, scene units) replaces the planar depth-bias bound of depthBias below
// by a fixed bias: the bound assumes a receiver that is a plane across the lookup's texels,
// which a strand is not (its own occlusion spans its diameter, while the bound at grazing
// light grows to several texels and swallows the strands just in front of it). Hair
// scenes give about two strand diameters (scenes/hair.json: 0.01).
//
// The pass runs only when an object asks for deep shadows (a curve shape requests the
// effect "deep_shadows") and the light casts shadow rays; otherwise the analysis turns it
// down, the report says why, and the light's shadows stay traced.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <istream>
#include <limits>
#include <optional>

#include "core/analysis/effects.h"
#include "core/effects/core_effects.h"
#include "core/effects/effects.h"
#include "core/error.h"
#include "core/integrators/shadow_rays.h"
#include "core/integrators/visibility.h"
#include "core/materials/material.h"  // channelMean
#include "core/math/float_error.h"
#include "core/media/tracking.h"
#include "core/passes/pass_cache.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "plugins/hair/deep_shadow_map.h"

namespace lancer::hair {
namespace {

// A spot whose cutoff is at most this gets one perspective face; a wider one a cube.
constexpr float kMaxSpotFaceDegrees = 60;
// Texel offsets are 32-bit: 6 faces of this many texels a side stay below 2^32. (The
// memory budget refuses far smaller maps under the default limit.)
constexpr int kMaxResolution = 26000;
// Surfaces recorded along one texel ray (the traced shadow ray stops after 64; a ray
// through more than this many transparent surfaces keeps the visibility it has there).
constexpr int kMaxHitsPerRay = 256;
// The memory reserved a texel before the build: its offset and two vertices (one step).
// A texel's real cost is 4 + 8 * (its vertices) bytes; the report's note gives the total.
constexpr uint64_t kReservedBytesPerTexel = sizeof(uint32_t) + 2 * sizeof(VisibilityVertex);

// The knobs, as validated from the light's "shadow_map" (or a listed pass's own keys).
struct Knobs {
  int resolution = 256;
  int raysPerTexel = 16;
  int volumeSteps = 16;
  float epsilon = 0.01f;
  DeepShadowMap::Filter filter = DeepShadowMap::Filter::Bilinear;

  void read(const Params& p) {
    resolution = p.integer("resolution", resolution, 1);
    raysPerTexel = p.integer("rays_per_texel", raysPerTexel, 1);
    volumeSteps = p.integer("volume_steps", volumeSteps, 1);
    if (volumeSteps > 4096)
      p.fail("volume_steps", "expected at most 4096 steps, got " + std::to_string(volumeSteps));
    if (p.has("epsilon") && p.raw("epsilon").is_number() && p.raw("epsilon").get<double>() < 0)
      p.fail("epsilon", "expected a tolerance >= 0, got " + describeJson(p.raw("epsilon")));
    epsilon = float(p.nonNegative("epsilon", epsilon));
    if (epsilon >= 1)
      p.fail("epsilon",
             "expected a tolerance below 1 (visibility is in [0, 1]), got " + describeJson(p.raw("epsilon")));
    filter = p.choice("filter", {"bilinear", "nearest"}, "bilinear") == "nearest"
                 ? DeepShadowMap::Filter::Nearest
                 : DeepShadowMap::Filter::Bilinear;
  }
  // After the memory reservation, so that an absurd size names the budget first.
  void checkResolution(const Params& p) const {
    if (resolution > kMaxResolution)
      p.fail("resolution", "expected at most " + std::to_string(kMaxResolution) + " texels a side, got " +
                               std::to_string(resolution));
  }
  Json json() const {
    return {{"resolution", resolution},
            {"rays_per_texel", raysPerTexel},
            {"volume_steps", volumeSteps},
            {"epsilon", epsilon},
            {"filter", filter == DeepShadowMap::Filter::Nearest ? "nearest" : "bilinear"}};
  }
};

// The faces a light's map needs: a cube for a point light and a wide spot, one face for
// a narrow spot and a directional light. 0: a light this method cannot map.
int faceCountFor(const LightProjection& p) {
  switch (p.kind) {
    case LightProjection::Kind::Point:
      return 6;
    case LightProjection::Kind::Spot:
      return p.cosCutoff >= std::cos(kMaxSpotFaceDegrees * kPi / 180) ? 1 : 6;
    case LightProjection::Kind::Directional:
      return 1;
    case LightProjection::Kind::None:
      return 0;
  }
  return 0;
}

// One surface crossed by a texel ray: its depth, which of the texel's rays, and tau.
struct Crossing {
  float depth;
  int ray;
  float tau;
};

class DeepShadowsPass final : public Pass {
 public:
  explicit DeepShadowsPass(const Params& p)
      : light_(p.integer("light", 0, 0)),
        label_(p.string("light_label", "lights[" + std::to_string(light_) + "]")) {
    knobs_.read(p);
    knobs_.checkResolution(p);
  }

  // Runs when an object requests deep shadows and the light casts shadow rays; the
  // report's entry "pass NAME" says which, or why not.
  void declareEffects(EffectsBuilder& b) const override {
    const std::string effect = "pass " + name;
    if (!b.requested("deep_shadows")) {
      b.decide(effect, false,
               label_ +
                   " has shadow_method deep_shadows, but no object asks for deep shadows (no hair or "
                   "volume): its shadows are ray traced");
    } else if (!b.runs("shadow_rays " + label_)) {
      b.decide(effect, false, label_ + " casts no shadow rays");
    } else {
      b.decide(effect, true,
               "deep shadow map of " + label_ + ": " + std::to_string(knobs_.resolution) +
                   "^2 texels a face, " + std::to_string(knobs_.raysPerTexel) + " rays a texel, epsilon " +
                   formatNumber(knobs_.epsilon));
      b.handle("deep_shadows");
    }
  }

  std::unique_ptr<PassResult> run(const Scene& scene, PassContext& ctx) const override {
    if (size_t(light_) >= scene.lights.size())
      throw Error(scene.name + ": pass '" + name + "': light " + std::to_string(light_) + " does not exist");
    const LightProjection projection = scene.lights[light_]->projection();
    const int faces = faceCountFor(projection);
    if (faces == 0)
      throw Error(scene.name + ": pass '" + name + "': " + label_ +
                  " is not a point, spot or directional light; deep shadow maps cannot be built for it");
    auto map = std::make_unique<DeepShadowMap>();
    map->resolution = knobs_.resolution;
    map->filter = knobs_.filter;
    map->raysPerTexel = knobs_.raysPerTexel;
    map->epsilon = knobs_.epsilon;
    if (projection.kind == LightProjection::Kind::Directional) {
      // An orthographic map over the scene's bounding sphere.
      Vec3f lower, upper;
      scene.embree->bounds(lower, upper);
      Vec3f centre(0.f);
      float radius = 1;
      if (lower.x <= upper.x && lower.y <= upper.y && lower.z <= upper.z) {
        centre = (lower + upper) * 0.5f;
        radius = std::max(0.5f * length(upper - lower) * 1.001f, 1e-6f);
      }
      map->setOrthographic(projection.direction, centre, radius);
    } else {
      float tanHalf = 1;
      if (faces == 1) {
        float c = std::clamp(projection.cosCutoff, -1.0f, 1.0f);
        tanHalf = std::max(std::sqrt(std::max(0.0f, 1 - c * c)) / c, 1e-4f);
      }
      map->setPerspective(projection.position, projection.direction, tanHalf, faces == 6);
    }
    map->faceCount = faces;

    const int res = knobs_.resolution;
    const int rows = faces * res;
    ctx.setTotal(rows);
    const bool transparentShadows = scene.effects.runs(effects::kTransparentShadows);
    const bool media = scene.effects.runs(effects::kMedia);
    std::vector<std::vector<uint32_t>> rowCounts(rows);
    std::vector<std::vector<VisibilityVertex>> rowVertices(rows);
    std::vector<uint64_t> rowExact(rows, 0);
    tbb::parallel_for(0, rows, [&](int row) {
      if (ctx.cancelled()) return;
      const int face = row / res, y = row % res;
      std::vector<Crossing> crossings;
      std::vector<float> rayVisibility(knobs_.raysPerTexel);
      std::vector<VisibilityVertex> exact;
      rowCounts[row].reserve(res);
      for (int x = 0; x < res; ++x) {
        crossings.clear();
        const uint64_t texel = uint64_t(row) * res + x;
        for (int k = 0; k < knobs_.raysPerTexel; ++k) {
          // Jittered: a uniform point in the texel per ray (deterministic per texel and ray).
          SampleStream jitter(0x6473686d /* "dshm" */, texel, uint32_t(k));
          Vec2f u = jitter.next2D();
          traceTexelRay(scene, *map, face, x + u.x, y + u.y, k, transparentShadows,
                        media ? knobs_.volumeSteps : 0, jitter, crossings);
        }
        buildExactFunction(crossings, knobs_.raysPerTexel, rayVisibility, exact);
        rowExact[row] += exact.size();
        std::vector<VisibilityVertex> compressed = compressVisibility(exact, knobs_.epsilon);
        rowCounts[row].push_back(uint32_t(compressed.size()));
        rowVertices[row].insert(rowVertices[row].end(), compressed.begin(), compressed.end());
      }
      ctx.advance();
    });
    if (ctx.cancelled()) return map;

    // Rows in order: the offsets are the running sum of the texels' vertex counts.
    uint64_t total = 0;
    for (const auto& v : rowVertices) total += v.size();
    if (total > std::numeric_limits<uint32_t>::max())
      throw Error(scene.name + ": pass '" + name +
                  "': the deep shadow map has more than 2^32 vertices; lower " +
                  "its resolution or rays_per_texel, or raise epsilon");
    map->offsets.reserve(size_t(rows) * res + 1);
    map->vertices.reserve(total);
    map->offsets.push_back(0);
    for (int row = 0; row < rows; ++row) {
      for (uint32_t count : rowCounts[row]) map->offsets.push_back(map->offsets.back() + count);
      map->vertices.insert(map->vertices.end(), rowVertices[row].begin(), rowVertices[row].end());
      map->exactVertices += rowExact[row];
    }
    return map;
  }

  bool cacheable() const override { return true; }
  // The scene's content key: every light and object, the materials (transparency),
  // and the files they read; the camera, film and frame-independent parts are left out.
  // With the build's own version: a map cached by an older algorithm is not read back.
  std::string cacheKey(const Scene& scene) const override {
    // Whether the media run changes what the map holds (traceTexelRay), and the
    // integrator is not part of contentKey: the same scene under whitted and under path.
    return ContentHash()
        .add(contentKey(scene, *this))
        .add("deep_shadows build 2")
        .add(scene.effects.runs(effects::kMedia) ? "with media" : "without media")
        .hex();
  }
  std::unique_ptr<PassResult> readResult(std::istream& in) const override {
    auto map = DeepShadowMap::read(in);
    if (!map || map->resolution != knobs_.resolution || map->raysPerTexel != knobs_.raysPerTexel)
      return nullptr;
    return map;
  }

  // Every surface along the texel ray through (x, y) of a face, as shadowTransmittance
  // would see it (core/integrators/shadow_rays.cpp): the shadow-ray mask (casts_shadows),
  // alpha cut-outs stepped over (intersectSurface), transparency t when transparent
  // shadows run, else every surface opaque (tau = 0, and nothing behind it counts).
  //
  // With media (volumeSteps > 0: the analysis runs "media"), null surfaces are seen too, to
  // follow the medium the ray is in, and each stretch of the ray in a medium adds
  // volumeSteps crossings, one per equal piece at its middle, with tau the piece's
  // transmittance (residual ratio tracking, core/media/tracking.h: unbiased, and exact in
  // a homogeneous medium; the channels' mean, as the map is grey). So V_k becomes a
  // staircase under the medium's exp(-int sigma_t), which the texel's rays and the
  // compression smooth. The pieces cover the medium's own extent in the stretch (its
  // majorant segments: a grid's box); a stretch that leaves the scene in an unbounded
  // medium ends kUnboundedMediumDepth beyond its start. The light's own medium: startMedium.
  static void traceTexelRay(const Scene& scene, const DeepShadowMap& map, int face, float x, float y, int k,
                            bool transparentShadows, int volumeSteps, SampleStream& samples,
                            std::vector<Crossing>& out) {
    Ray r;
    Vec3f d;  // unit
    map.texelRay(face, x, y, r.origin, d);
    r.direction = d;
    r.mask = kShadowRayMask;
    if (!isValidRay(r)) return;
    const bool media = volumeSteps > 0;
    MediumId medium = media ? startMedium(scene, r) : kVacuum;
    for (int n = 0; n < kMaxHitsPerRay; ++n) {
      const Vec3f start = r.origin;
      RayHit rh;
      // Both may move r past cut-outs.
      bool hit = media ? intersectSurfaceOrBoundary(scene, r, rh) : intersectSurface(scene, r, rh);
      if (const Medium* m = scene.medium(medium)) {
        float length = hit ? lancer::length(r.origin + r.direction * rh.t - start) : kUnboundedMediumDepth;
        if (!addMediumCrossings(map, *m, start, d, length, !hit, volumeSteps, k, samples, out)) return;
      }
      if (!hit) return;
      const SceneObject& object = scene.objectOf(rh);
      SurfaceHit surface = object.shape->surfaceHit(r, rh);
      if (!object.material->nullSurface) {
        const Transparency& transparency = object.material->transparency;
        float tau = 0;
        // The traced shadow ray goes the other way (-d); the transparency reads |cos| only.
        if (transparentShadows && transparency.enabled())
          tau = std::clamp(transparency.at(dot(surface.ns, -d), pointQuery(object, surface)), 0.0f, 1.0f);
        out.push_back({map.depthOf(surface.p), k, tau});
        if (tau <= 0) return;
      }
      if (media) medium = object.crossedMedium(dot(surface.ng, d) < 0, medium);
      // On from just past the surface, as the shadow ray does.
      r.origin = offsetRayOrigin(surface.p, surface.pError, surface.ng, d);
      r.tMin = 0;
      r.tMax = std::numeric_limits<float>::infinity();
    }
  }

  static constexpr float kUnboundedMediumDepth = 1000;

  // The medium the light sits in: the near side of the first medium boundary along the
  // texel ray, whatever surfaces come before it (they do not change the medium); with no
  // boundary on the ray, the camera's medium (the one that fills the scene outside every
  // bounded medium).
  static MediumId startMedium(const Scene& scene, Ray r) {
    const Vec3f d = normalize(r.direction);
    for (int n = 0; n < kMaxHitsPerRay; ++n) {
      RayHit rh;
      if (!intersectSurfaceOrBoundary(scene, r, rh)) break;
      const SceneObject& object = scene.objectOf(rh);
      SurfaceHit surface = object.shape->surfaceHit(r, rh);
      if (object.mediumTransition()) return dot(surface.ng, d) < 0 ? object.exterior : object.interior;
      r.origin = offsetRayOrigin(surface.p, surface.pError, surface.ng, d);
      r.tMin = 0;
      r.tMax = std::numeric_limits<float>::infinity();
    }
    return scene.cameraMedium;
  }

  // volumeSteps crossings over [0, length] of start + t d in `medium`; false when the ray's
  // visibility is 0 after them (nothing behind counts).
  static bool addMediumCrossings(const DeepShadowMap& map, const Medium& medium, const Vec3f& start,
                                 const Vec3f& d, float length, bool unbounded, int volumeSteps, int k,
                                 SampleStream& samples, std::vector<Crossing>& out) {
    // The pieces span only where the medium is: from its first majorant segment to its
    // last within the stretch (a small cloud in a large null box gets all its steps).
    float first = std::numeric_limits<float>::infinity(), last = 0;
    forEachMajorant(medium, start, d, unbounded ? std::numeric_limits<float>::infinity() : length,
                    [&](const MajorantSegment& s) {
                      first = std::min(first, s.t0);
                      last = s.t1;
                      return true;
                    });
    last = std::min(last, length);
    if (!(last > first)) return true;
    const float piece = (last - first) / volumeSteps;
    for (int i = 0; i < volumeSteps; ++i) {
      Vec3f from = start + d * (first + piece * i);
      float tau = channelMean(lancer::transmittance(medium, from, d, piece, samples));
      if (tau >= 1) continue;
      out.push_back({map.depthOf(from + d * (0.5f * piece)), k, std::clamp(tau, 0.0f, 1.0f)});
      if (tau <= 0) return false;
    }
    return true;
  }

  // The texel's exact visibility V(z) = (1/S) sum_k prod_{z_kj < z} tau_kj as vertices:
  // crossings by depth; at each depth where rays cross surfaces, V drops by
  //   sum over those crossings of V_k(before) (1 - tau) / S
  // (V_k the ray's own product so far): a step, two vertices at one depth (before, after).
  // Between steps V is flat.
  static void buildExactFunction(std::vector<Crossing>& crossings, int rays,
                                 std::vector<float>& rayVisibility, std::vector<VisibilityVertex>& exact) {
    exact.clear();
    if (crossings.empty()) return;
    std::stable_sort(crossings.begin(), crossings.end(),
                     [](const Crossing& a, const Crossing& b) { return a.depth < b.depth; });
    std::fill(rayVisibility.begin(), rayVisibility.end(), 1.0f);
    double v = 1;  // in double: a texel may sum thousands of small drops
    const double share = 1.0 / rays;
    for (size_t i = 0; i < crossings.size();) {
      const float depth = crossings[i].depth;
      const double before = v;
      for (; i < crossings.size() && crossings[i].depth == depth; ++i) {
        float& vk = rayVisibility[crossings[i].ray];
        v -= share * vk * (1 - crossings[i].tau);
        vk *= crossings[i].tau;
      }
      v = std::max(v, 0.0);
      exact.push_back({depth, float(before)});
      exact.push_back({depth, float(v)});
    }
  }

  static std::string formatNumber(float x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", double(x));
    return buf;
  }

 private:
  int light_;
  std::string label_;
  Knobs knobs_;
};

// The light's side: validates the knobs, requires the pass, and after the passes ran
// looks shadow tests up in the map (or traces, when the analysis turned the pass down).
class DeepShadowsMethod final : public ShadowMethod {
 public:
  DeepShadowsMethod(const Params& lightParams, BuildContext&) {
    if (lightParams.has("shadow_map")) {
      Params p = lightParams.object("shadow_map");
      knobs_.read(p);
      if (p.has("bias")) fixedBias_ = float(p.nonNegative("bias"));
      p.finish();
      knobParams_.emplace(p);
    }
  }

  void bind(const Light& light, size_t index, const Params& lp, BuildContext& context) override {
    const int faces = faceCountFor(light.projection());
    if (faces == 0)
      lp.fail("shadow_method", "deep_shadows needs a point, spot or directional light; a '" + light.type +
                                   "' light keeps ray-traced shadows (shadow_method: ray)");
    const std::string label = lightLabel(light, index);
    const uint64_t texels = uint64_t(faces) * uint64_t(knobs_.resolution) * uint64_t(knobs_.resolution);
    const Params& where = knobParams_ ? *knobParams_ : lp;
    context.reserveMemory(where, knobParams_ ? "resolution" : "shadow_method",
                          saturatingMul(texels, kReservedBytesPerTexel),
                          "the deep shadow map of " + label + " (" + std::to_string(faces) + " x " +
                              std::to_string(knobs_.resolution) + "^2 texels)");
    if (knobParams_) knobs_.checkResolution(*knobParams_);
    passName_ = lp.path() + ".deep_shadows";
    Json spec = knobs_.json();
    spec["type"] = "deep_shadows";
    spec["light"] = index;
    spec["light_label"] = label;
    context.requirePass(passName_, spec, lp.path());
  }

  void prepare(const Scene& scene) override {
    map_ = scene.passResults.find<DeepShadowMap>(passName_);
    holdsMedia_ = map_ && scene.effects.runs(effects::kMedia);  // the pass walked the media
  }
  bool holdsMedia() const override { return holdsMedia_; }

  float transmittance(const Scene& scene, const Vec3f& p, const Vec3f& pError, const Vec3f& ng,
                      const LightSample& ls, RayCounters& counters) const override {
    if (!map_) return shadowTransmittance(scene, p, pError, ng, ls, counters);
    return map_->visibility(p, depthBias(*map_, p, pError, ng, ls.wi, fixedBias_));
  }

  // How much shallower than p the map is read, as a bound on how much shallower p's own
  // surface can appear in the rays the lookup reads. Those rays pass within
  // D = footprint * sqrt(2) texel widths of p (footprintTexels per axis); on the plane
  // through p with normal ng, a point at distance D across the light ray lies at most
  // D tan(theta) nearer the light, theta between ng and the light direction. Plus p's
  // own rounding error (|pError|, twice: the surface's hits in the map carry as much) and
  // the rounding of a depth (2^-20 relative). tan(theta) is capped at kMaxSlope (about
  // 83 degrees): at more grazing angles the bound would swallow real occluders, and the
  // receiver may shadow itself there instead (docs/deep_shadows.md). A point without a
  // surface (ng = 0, in a medium) has only the rounding term. The "bias" key (fixed >= 0)
  // replaces the planar term.
  static float depthBias(const DeepShadowMap& map, const Vec3f& p, const Vec3f& pError, const Vec3f& ng,
                         const Vec3f& wi, float fixed) {
    constexpr float kMaxSlope = 8;
    float depth = map.depthOf(p);
    float bias = 2 * length(pError) + std::abs(depth) * 0x1p-20f;
    if (fixed >= 0) return bias + fixed;
    if (!isBlack(ng)) {
      float c = std::abs(dot(ng, wi));
      float s = std::sqrt(std::max(0.0f, 1 - c * c));
      float slope = c * kMaxSlope > s ? s / c : kMaxSlope;
      bias += map.footprintTexels() * float(M_SQRT2) * map.texelWidth(depth) * slope;
    }
    return bias;
  }

 private:
  Knobs knobs_;
  std::optional<Params> knobParams_;
  std::string passName_;
  const DeepShadowMap* map_ = nullptr;
  bool holdsMedia_ = false;
  float fixedBias_ = -1;  // the "bias" key; < 0: the planar bound
};

}  // namespace
}  // namespace lancer::hair

LANCER_REGISTER_TYPE(Pass, "deep_shadows", [](const lancer::Params& p, lancer::BuildContext&) {
  return std::unique_ptr<lancer::Pass>(std::make_unique<lancer::hair::DeepShadowsPass>(p));
});
LANCER_REGISTER_IN(lancer::ShadowMethod, "shadow_method", "deep_shadows",
                   [](const lancer::Params& p, lancer::BuildContext& context) {
                     return std::unique_ptr<lancer::ShadowMethod>(
                         std::make_unique<lancer::hair::DeepShadowsMethod>(p, context));
                   });
