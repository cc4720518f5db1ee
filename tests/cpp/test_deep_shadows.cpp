// Deep shadow maps (plugins/hair: the pass and shadow method "deep_shadows"): the map's
// visibility against the traced transmittance it stands for (shadowTransmittance), the
// compression's error bound, monotone functions, when the pass runs, and bad input. Each
// check comes with a control that must fail it. Maps are small (a few seconds in all).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>

#include "core/error.h"
#include "core/integrators/shadow_rays.h"
#include "core/render/renderer.h"
#include "plugins/hair/deep_shadow_map.h"
#include "test_helpers.h"

using namespace lancer;
using lancer::hair::DeepShadowMap;
using lancer::hair::VisibilityVertex;

namespace {

const bool kTestPluginPath = test::putTestPluginsFirst();

// The largest |exact - compressed| over a piecewise-linear function given by vertices
// (steps as two vertices at one depth): both are linear between the union of their
// vertex depths, so it is checked there, on both sides of each depth.
float maxError(const std::vector<VisibilityVertex>& exact, const std::vector<VisibilityVertex>& compressed) {
  std::vector<float> depths;
  for (const auto& v : exact) depths.push_back(v.depth);
  for (const auto& v : compressed) depths.push_back(v.depth);
  float worst = 0;
  for (float d : depths)
    for (float z : {d, std::nextafter(d, -1e30f), d - 1e-4f, d + 1e-4f}) {
      float e = hair::evaluateVisibility(exact.data(), exact.size(), z);
      float c = hair::evaluateVisibility(compressed.data(), compressed.size(), z);
      // Just below a step the exact function is the value before it; allow the float
      // neighbour to fall on either side of the compressed step at the same depth.
      worst = std::max(worst, std::abs(e - c));
    }
  return worst;
}

// Depths increasing, visibility non-increasing, in [-undershoot, 1] (a compressed
// function may end up to epsilon below 0; the lookup clamps).
bool monotone(const VisibilityVertex* v, size_t n, float undershoot = 0) {
  for (size_t i = 0; i < n; ++i) {
    if (!(v[i].visibility >= -undershoot - 1e-6f && v[i].visibility <= 1 + 1e-6f)) return false;
    if (i > 0 && (v[i].depth < v[i - 1].depth || v[i].visibility > v[i - 1].visibility)) return false;
  }
  return true;
}

// A texel-like step function: `steps` crossings at increasing depths, each passing tau.
std::vector<VisibilityVertex> stepFunction(std::mt19937& rng, int steps) {
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<VisibilityVertex> f;
  float z = 1, v = 1;
  for (int i = 0; i < steps; ++i) {
    z += 0.01f + 0.1f * u(rng);
    float before = v;
    v *= 1 - 0.2f * u(rng) * u(rng);  // small drops, as strands averaged over a texel
    f.push_back({z, before});
    f.push_back({z, v});
  }
  return f;
}

struct Rendered {
  std::unique_ptr<RenderScene> scene;
  std::vector<PassRecord> passes;
};

Rendered renderScene(const std::string& text) {
  Rendered r;
  r.scene = test::scene(text.c_str());
  RenderControl control;
  r.passes = render(*r.scene, {0, 1}, control).passes;
  return r;
}

const DeepShadowMap* mapOf(const Scene& scene, int light = 0) {
  return scene.passResults.find<DeepShadowMap>("lights[" + std::to_string(light) + "].deep_shadows");
}

// The light sample of light 0 seen from p.
LightSample sampleLight(const Scene& scene, const Vec3f& p) {
  LightSample ls;
  SampleStream samples(0, 0, 0);
  scene.lights[0]->sample(p, samples, ls);
  return ls;
}

const char* kCamera =
    R"("camera": {"type": "orthographic", "position": [0, 0, 10], "look_at": [0, 0, 0], "height": 2},
  "film": {"width": 2, "height": 2, "spp": 1},)";

// Three transparent horizontal sheets (t = 0.7, 0.5, 0.8) between y = 1 and 2, a floor at
// y = 0, and one strand far off (it only asks for deep shadows).
std::string slabScene(const std::string& light) {
  std::string sheets;
  const double heights[3] = {1.0, 1.5, 2.0};
  const char* materials[3] = {"a", "b", "c"};
  for (int i = 0; i < 3; ++i)
    sheets += R"({"type": "quad", "corner": [-3, )" + std::to_string(heights[i]) +
              R"(, -3], "edge_u": [0, 0, 6], "edge_v": [6, 0, 0], "material": ")" + materials[i] + R"("},)";
  return std::string("{") + kCamera + R"(
    "materials": {"a": {"type": "phong", "kd": 0.5, "transparency": 0.7},
                  "b": {"type": "phong", "kd": 0.5, "transparency": 0.5},
                  "c": {"type": "phong", "kd": 0.5, "transparency": 0.8}},
    "lights": [)" +
         light + R"(],
    "objects": [)" +
         sheets + R"(
      {"type": "quad", "corner": [-3, 0, -3], "edge_u": [0, 0, 6], "edge_v": [6, 0, 0]},
      {"type": "test_curves", "points": [20, 0, 20, 20, 1, 20], "radius": 0.01}]})";
}

}  // namespace

// The greedy compression keeps every sample within epsilon, stays monotone and drops
// vertices; epsilon 0 is exact. Control: the same functions compressed with 4 epsilon
// break the epsilon bound.
TEST_CASE("DeepShadows.CompressionErrorBound") {
  std::mt19937 rng(7);
  const float eps = 0.01f;
  size_t exactCount = 0, compressedCount = 0;
  float worstControl = 0;
  for (int trial = 0; trial < 200; ++trial) {
    auto f = stepFunction(rng, 1 + trial % 60);
    auto c = hair::compressVisibility(f, eps);
    INFO("trial " << trial);
    REQUIRE(maxError(f, c) <= eps * (1 + 1e-4f) + 1e-6f);
    REQUIRE(monotone(c.data(), c.size(), eps));
    REQUIRE(c.size() <= f.size());
    exactCount += f.size();
    compressedCount += c.size();
    auto exact = hair::compressVisibility(f, 0);
    REQUIRE(maxError(f, exact) <= 1e-6f);
    worstControl = std::max(worstControl, maxError(f, hair::compressVisibility(f, 4 * eps)));
  }
  CHECK(compressedCount * 2 < exactCount);  // measured: 44% of the vertices
  CHECK(worstControl > eps);                // control
  // A single step and an empty function.
  std::vector<VisibilityVertex> step{{2, 1}, {2, 0.25f}};
  CHECK(hair::compressVisibility(step, eps).size() == 2);
  CHECK(hair::evaluateVisibility(step.data(), 2, 1.9f) == 1);
  CHECK(hair::evaluateVisibility(step.data(), 2, 2.1f) == 0.25f);
  CHECK(hair::compressVisibility({}, eps).empty());
  CHECK(hair::evaluateVisibility(nullptr, 0, 5) == 1);
}

// Sheets of constant transparency: away from their edges the map's visibility equals
// the traced transmittance within epsilon (there is no filtering error: the function is
// the same in every texel), at every depth: below each sheet, between them, on the
// floor, for a point light (a cube map), a narrow spot (one face) and a directional light
// (orthographic). Control: the same points looked up one sheet deeper differ.
TEST_CASE("DeepShadows.MatchesTracedShadowsThroughSheets") {
  const char* lights[] = {
      R"({"type": "point", "position": [0.3, 4, 0.2], "intensity": 10, "shadow_method": "deep_shadows",
          "shadow_map": {"resolution": 64, "rays_per_texel": 4, "epsilon": 0.02}})",
      R"({"type": "spot", "position": [0.3, 4, 0.2], "direction": [0, -1, 0], "cutoff": 40, "intensity": 10,
          "shadow_method": "deep_shadows", "shadow_map": {"resolution": 64, "rays_per_texel": 4, "epsilon": 0.02}})",
      R"({"type": "directional", "direction": [0.1, -1, 0.05], "intensity": 1, "shadow_method": "deep_shadows",
          "shadow_map": {"resolution": 64, "rays_per_texel": 4, "epsilon": 0.02, "filter": "nearest"}})"};
  for (const char* light : lights) {
    Rendered r = renderScene(slabScene(light));
    const Scene& scene = *r.scene;
    const DeepShadowMap* map = mapOf(scene);
    INFO(light);
    REQUIRE(map);
    REQUIRE(scene.lights[0]->shadowMethod);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-0.8f, 0.8f);
    int controlDiffers = 0;
    for (float y : {0.0f, 0.5f, 1.25f, 1.75f, 2.5f}) {
      for (int k = 0; k < 20; ++k) {
        Vec3f p{u(rng), y, u(rng)};
        Vec3f ng(0, 1, 0), pError(1e-6f);
        LightSample ls = sampleLight(scene, p);
        RayCounters counters;
        float traced = shadowTransmittance(scene, p, pError, ng, ls, counters);
        float deep = scene.lights[0]->shadowMethod->transmittance(scene, p, pError, ng, ls, counters);
        INFO("p = " << p.x << " " << p.y << " " << p.z);
        REQUIRE(std::abs(deep - traced) <= 0.02f + 1e-4f);
        if (std::abs(map->visibility(p, -0.5f) - traced) > 0.05f) ++controlDiffers;  // control: deeper
      }
    }
    CHECK(controlDiffers >= 60);  // every point but those above the sheets (y = 2.5)
  }
}

// A cloud of strands (opaque and transparent ones) and a transparent sheet under a point
// light: the map looked up at receivers on the floor and at points inside the cloud,
// against the traced transmittance averaged over the same footprint (rays through the
// point's depth, jittered by the lookup's kernel: bilinear between texels of jittered
// rays is a quadratic B-spline, a sum of three uniform offsets per axis). The map's own
// estimate averages rays_per_texel rays of four texels, so each lookup has sampling
// noise besides epsilon; the test bounds the mean error (no bias: within epsilon +
// 0.01; measured -0.015) and the RMS error (0.08; measured 0.051, most of it the noise of
// the 256-ray reference and of the map's own rays). Reference points on the floor lie on
// it, those in the cloud outside the strands, or behind the wall of the one they are in.
// Control: against the traced transmittance of a cloud whose strands pass 0.8 instead of
// 0.4, the mean error is large.
TEST_CASE("DeepShadows.MatchesTracedShadowsThroughStrands") {
  // The strands' end points, to keep reference points out of them: round curves are
  // one-sided (a shadow ray from inside a strand does not meet its wall), while the map
  // counts the wall a point inside lies behind.
  std::vector<std::pair<Vec3f, Vec3f>> segments;
  auto sceneText = [&](double t) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-0.6f, 0.6f);
    std::string strands;
    segments.clear();
    for (int i = 0; i < 120; ++i) {
      float x = u(rng), z = u(rng), y = 1.2f + 0.5f * u(rng);
      float y1 = y + 0.2f * u(rng), z1 = z + 0.3f * u(rng);
      segments.push_back({Vec3f(x - 0.4f, y, z), Vec3f(x + 0.4f, y1, z1)});
      strands += std::string(R"({"type": "test_curves", "basis": "linear", "radius": 0.015, "material": ")") +
                 (i % 3 ? "fur" : "dark") + R"(", "points": [)" + std::to_string(x - 0.4f) + "," +
                 std::to_string(y) + "," + std::to_string(z) + "," + std::to_string(x + 0.4f) + "," +
                 std::to_string(y1) + "," + std::to_string(z1) + "]},";
    }
    return std::string("{") + kCamera + R"(
      "materials": {"fur": {"type": "phong", "kd": 0.5, "transparency": )" +
           std::to_string(t) + R"(},
                    "dark": {"type": "phong", "kd": 0.5},
                    "veil": {"type": "phong", "kd": 0.5, "transparency": 0.6}},
      "lights": [{"type": "point", "position": [0.1, 4, 0.05], "intensity": 10, "shadow_method": "deep_shadows",
                  "shadow_map": {"resolution": 48, "rays_per_texel": 64, "epsilon": 0.01}}],
      "objects": [)" +
           strands + R"(
        {"type": "quad", "corner": [-3, 0.9, -3], "edge_u": [0, 0, 6], "edge_v": [3, 0, 0], "material": "veil"},
        {"type": "quad", "corner": [-3, 0, -3], "edge_u": [0, 0, 6], "edge_v": [6, 0, 0]}]})";
  };
  Rendered r = renderScene(sceneText(0.4));
  Rendered other = renderScene(sceneText(0.8));  // the control's cloud
  const Scene& scene = *r.scene;
  const DeepShadowMap* map = mapOf(scene);
  REQUIRE(map);
  const float eps = 0.01f;

  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f), unit(0, 1);
  double sum = 0, sumSq = 0, sumControl = 0;
  int n = 0;
  // The strand q lies in (or within a margin of), or -1.
  auto strandAt = [&](const Vec3f& q, float radius) {
    for (size_t i = 0; i < segments.size(); ++i) {
      const auto& [a, b] = segments[i];
      float h = std::clamp(dot(q - a, b - a) / dot(b - a, b - a), 0.0f, 1.0f);
      if (length(q - (a + (b - a) * h)) < radius) return int(i);
    }
    return -1;
  };
  auto insideStrand = [&](const Vec3f& q) { return strandAt(q, 0.017f) >= 0; };  // radius 0.015 + a margin
  for (int k = 0; k < 120; ++k) {
    // Half on the floor (a surface facing up), half in the cloud (no surface: ng = 0),
    // never inside a strand.
    bool floor = k % 2 == 0;
    Vec3f p{u(rng), floor ? 0.0f : 1.2f + 0.6f * u(rng), u(rng)};
    if (insideStrand(p)) continue;
    Vec3f ng = floor ? Vec3f(0, 1, 0) : Vec3f(0.f), pError = floor ? Vec3f(1e-6f) : Vec3f(0.f);
    RayCounters counters;
    LightSample ls = sampleLight(scene, p);
    float deep = scene.lights[0]->shadowMethod->transmittance(scene, p, pError, ng, ls, counters);
    int face;
    float x, y;
    REQUIRE(map->locate(p, face, x, y));
    float depth = map->depthOf(p);
    double ref = 0, refControl = 0;
    int kRef = 0;
    for (int j = 0; j < 256; ++j) {
      float ox = unit(rng) + unit(rng) + unit(rng) - 1.5f, oy = unit(rng) + unit(rng) + unit(rng) - 1.5f;
      Vec3f o, d;
      map->texelRay(face, x + ox, y + oy, o, d);
      // On the floor: where the ray meets it (at p's radial depth it could lie just under
      // the floor, which then blocks). In the cloud: at p's depth, outside the strands.
      // A point in the cloud inside a strand is, for the map, behind the wall it entered
      // by (V counts every surface shallower than the point); the traced ray from there
      // does not see that wall (round curves are one-sided), so it is multiplied in here:
      // the strand's tau (dark ones, every third, are opaque).
      Vec3f q = floor ? o + d * (-o.y / d.y) : o + d * depth;
      int in = floor ? -1 : strandAt(q, 0.015f);
      double wall = in < 0 ? 1 : (in % 3 ? 0.4 : 0), wallControl = in < 0 ? 1 : (in % 3 ? 0.8 : 0);
      ++kRef;
      LightSample lq = sampleLight(scene, q);
      ref += wall * shadowTransmittance(scene, q, pError, ng, lq, counters);
      refControl += wallControl * shadowTransmittance(*other.scene, q, pError, ng, lq, counters);
    }
    ref /= kRef;
    refControl /= kRef;
    sum += deep - ref;
    sumSq += (deep - ref) * (deep - ref);
    sumControl += deep - refControl;
    ++n;
  }
  double mean = sum / n, rms = std::sqrt(sumSq / n), meanControl = sumControl / n;
  INFO("mean error " << mean << ", rms " << rms << ", control mean " << meanControl);
  WARN("strand cloud: mean error " << mean << ", rms " << rms << "; vertices " << map->vertices.size()
                                   << " of " << map->exactVertices << " exact, " << map->bytes()
                                   << " bytes; built in " << r.passes.at(0).seconds << " s");
  CHECK(std::abs(mean) <= eps + 0.01);
  CHECK(rms <= 0.08);
  CHECK(std::abs(meanControl) > 0.05);  // control

  // Every texel's function is monotone; the compression kept a fraction of the vertices.
  size_t bad = 0;
  for (size_t t = 0; t + 1 < map->offsets.size(); ++t)
    if (!monotone(map->vertices.data() + map->offsets[t], map->offsets[t + 1] - map->offsets[t], eps)) ++bad;
  CHECK(bad == 0);
  CHECK(map->vertices.size() * 2 < map->exactVertices);
  std::vector<VisibilityVertex> rising{{1, 0.5f}, {2, 0.7f}};
  CHECK_FALSE(monotone(rising.data(), rising.size()));  // control of the check

  // The map reads back from its serialisation as it was written (the pass cache).
  std::stringstream io;
  map->write(io);
  auto back = DeepShadowMap::read(io);
  REQUIRE(back);
  CHECK(back->vertices.size() == map->vertices.size());
  Vec3f p(0.1f, 1.1f, 0.2f);
  CHECK(back->visibility(p, 0) == map->visibility(p, 0));
}

// The pass runs only when an object asks for deep shadows and the light casts shadows;
// the report says why not, and times it when it runs. Without it the light traces.
// A slab of homogeneous medium (sigma_t 0.7, inside a null box from y = 1 to 2) under a
// point light, with path tracing running media: the map holds the medium's transmittance
// exp(-0.7 L) (L the light ray's length in the slab) at receivers below the slab and
// inside it, within 0.03 of the traced transmittance through the medium and of the
// closed form. Control: the closed form of a slab of sigma_t 0.8 is more than 0.03 off
// below the slab. Then the light inside the fog (its medium found past an opaque floor),
// and the method holding no media when the pass does not run.
TEST_CASE("DeepShadows.IncludeVolumes") {
  std::string scene = std::string("{") + kCamera + R"(
    "integrator": {"type": "path", "max_depth": 4},
    "media": {"fog": {"type": "homogeneous", "sigma_a": 0.3, "sigma_s": 0.4}},
    "lights": [{"type": "point", "position": [0.2, 4, 0.1], "intensity": 10, "shadow_method": "deep_shadows",
                "shadow_map": {"resolution": 64, "rays_per_texel": 4, "epsilon": 0.005, "volume_steps": 32}}],
    "objects": [
      {"type": "box", "min": [-3, 1, -3], "max": [3, 2, 3], "material": "null", "interior": "fog"},
      {"type": "quad", "corner": [-3, 0, -3], "edge_u": [0, 0, 6], "edge_v": [6, 0, 0]},
      {"type": "test_curves", "points": [20, 0, 20, 20, 1, 20], "radius": 0.01}]})";
  Rendered r = renderScene(scene);
  const Scene& s = *r.scene;
  REQUIRE(mapOf(s));
  REQUIRE(s.effects.runs("media"));
  const Vec3f light(0.2f, 4, 0.1f);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.8f, 0.8f);
  int controlFails = 0, checked = 0;
  for (float y : {0.0f, 0.5f, 1.3f, 1.7f}) {
    for (int k = 0; k < 20; ++k) {
      Vec3f p{u(rng), y, u(rng)};
      Vec3f toLight = light - p;
      float inSlab = (std::min(2.0f, light.y) - std::max(1.0f, p.y)) * length(toLight) / toLight.y;
      Vec3f ng = y == 0 ? Vec3f(0, 1, 0) : Vec3f(0.f), pError = y == 0 ? Vec3f(1e-6f) : Vec3f(0.f);
      LightSample ls = sampleLight(s, p);
      RayCounters counters;
      float deep = s.lights[0]->shadowMethod->transmittance(s, p, pError, ng, ls, counters);
      SampleStream samples(1, uint64_t(k), 0);
      MediumId start = y > 1 ? MediumId(1) : kVacuum;
      float traced = shadowTransmittanceInMedia(s, p, pError, ng, ls, start, samples, counters).x;
      INFO("p = " << p.x << " " << p.y << " " << p.z << ", deep " << deep << ", traced " << traced);
      CHECK(std::abs(traced - std::exp(-0.7f * inSlab)) < 1e-4f);  // exact: the control equals sigma_t
      CHECK(std::abs(deep - std::exp(-0.7f * inSlab)) < 0.03f);
      ++checked;
      if (y < 1 && std::abs(deep - std::exp(-0.8f * inSlab)) > 0.03f) ++controlFails;
    }
  }
  CHECK(checked == 80);
  CHECK(controlFails == 40);
  CHECK(s.lights[0]->shadowMethod->holdsMedia());  // so path asks the map, not the fog

  // The light inside the fog, which also fills the space down to the floor it lights: the
  // texel rays start in the fog (the near side of the first boundary behind the floor,
  // found past the opaque floor), and a receiver on the floor sees exp(-0.7 L) over the
  // whole way from the light.
  std::string inside = scene;
  inside.replace(inside.find(R"("min": [-3, 1, -3], "max": [3, 2, 3])"), 36,
                 R"("min": [-3, -1, -3], "max": [3, 5, 3])");
  Rendered in = renderScene(inside);
  const Scene& si = *in.scene;
  for (int k = 0; k < 20; ++k) {
    Vec3f p{u(rng), 0, u(rng)};
    LightSample ls = sampleLight(si, p);
    RayCounters counters;
    float deep = si.lights[0]->shadowMethod->transmittance(si, p, Vec3f(1e-6f), Vec3f(0, 1, 0), ls, counters);
    INFO("p = " << p.x << " " << p.z << ", deep " << deep);
    CHECK(std::abs(deep - std::exp(-0.7f * length(light - p))) < 0.03f);
  }

  // Without a strand the pass does not run: the method holds no media and path traces
  // the fog itself.
  std::string noStrand = scene;
  noStrand.replace(noStrand.find(R"(,
      {"type": "test_curves")"),
                   std::string::npos, "]}");
  Rendered down = renderScene(noStrand);
  CHECK_FALSE(mapOf(*down.scene));
  CHECK_FALSE(down.scene->lights[0]->shadowMethod->holdsMedia());
}

TEST_CASE("DeepShadows.PassOnlyWhenNeeded") {
  const std::string light = R"({"type": "point", "position": [0, 4, 0], "intensity": 10,
      "shadow_method": "deep_shadows", "shadow_map": {"resolution": 8, "rays_per_texel": 1}})";
  std::string without = slabScene(light);
  // The same scene with no strand.
  without.replace(without.find(R"(,
      {"type": "test_curves")"),
                  std::string::npos, "]}");
  {
    Rendered r = renderScene(without);
    CHECK(r.scene->passes.empty());
    CHECK(r.passes.empty());
    CHECK_FALSE(mapOf(*r.scene));
    const Effect* e = r.scene->effects.find("pass lights[0].deep_shadows");
    REQUIRE(e);
    CHECK_FALSE(e->runs);
    CHECK(e->why ==
          "lights[0] (point) has shadow_method deep_shadows, but no object asks for deep shadows (no hair or "
          "volume): its shadows are ray traced");
    // The light traces: the method answers as the traced shadow.
    Vec3f p(0.2f, 0, 0.1f);
    LightSample ls = sampleLight(*r.scene, p);
    RayCounters c;
    CHECK(r.scene->lights[0]->shadowMethod->transmittance(*r.scene, p, Vec3f(1e-6f), Vec3f(0, 1, 0), ls, c) ==
          shadowTransmittance(*r.scene, p, Vec3f(1e-6f), Vec3f(0, 1, 0), ls, c));
  }
  {
    Rendered r = renderScene(slabScene(light));
    REQUIRE(r.scene->passes.size() == 1);
    REQUIRE(r.passes.size() == 1);
    CHECK(r.passes[0].name == "lights[0].deep_shadows");
    CHECK(r.passes[0].type == "deep_shadows");
    CHECK(r.passes[0].seconds > 0);
    const Effect* e = r.scene->effects.find("pass lights[0].deep_shadows");
    REQUIRE(e);
    CHECK(e->runs);
    CHECK(e->why == "deep shadow map of lights[0] (point): 8^2 texels a face, 1 rays a texel, epsilon 0.01");
    CHECK(mapOf(*r.scene));
  }
  {
    std::string off = slabScene(R"({"type": "point", "position": [0, 4, 0], "intensity": 10, "shadows": false,
      "shadow_method": "deep_shadows"})");
    auto scene = test::scene(off.c_str());
    CHECK(scene->passes.empty());
    CHECK(scene->effects.find("pass lights[0].deep_shadows")->why ==
          "lights[0] (point) casts no shadow rays");
  }
  {
    // A scene that names no shadow method has no method object at all (a pointer test).
    auto scene =
        test::scene(slabScene(R"({"type": "point", "position": [0, 4, 0], "intensity": 10})").c_str());
    CHECK_FALSE(scene->lights[0]->shadowMethod);
    CHECK(scene->passes.empty());
  }
}

// Bad input: one clear line each.
TEST_CASE("DeepShadows.BadInput") {
  auto load = [](const std::string& light) { return test::scene(slabScene(light).c_str()); };
  // The known names: the core's 'ray' and the plugins' methods, in the loader's order
  // (loaded plugins' types first, so it depends on what this process loaded before).
  REQUIRE_THROWS_WITH(
      load(R"({"type": "point", "position": [0, 4, 0], "intensity": 1, "shadow_method": "magic"})"),
      Catch::Matchers::Equals(
          "test: lights[0].shadow_method: unknown shadow_method type 'magic' (known: ray, "
          "deep_shadows)") ||
          Catch::Matchers::Equals("test: lights[0].shadow_method: unknown shadow_method type 'magic' (known: "
                                  "deep_shadows, ray)"));
  REQUIRE_THROWS_WITH(load(R"({"type": "point", "position": [0, 4, 0], "intensity": 1,
                               "shadow_method": "deep_shadows", "shadow_map": {"resolution": 0}})"),
                      "test: lights[0].shadow_map.resolution: expected an integer >= 1, got 0");
  REQUIRE_THROWS_WITH(
      load(R"({"type": "point", "position": [0, 4, 0], "intensity": 1,
                               "shadow_method": "deep_shadows", "shadow_map": {"resolution": 20000}})"),
      Catch::Matchers::StartsWith("test: lights[0].shadow_map.resolution: the deep shadow map of "
                                  "lights[0] (point) (6 x 20000^2 texels) would need "));
  REQUIRE_THROWS_WITH(load(R"({"type": "point", "position": [0, 4, 0], "intensity": 1,
                               "shadow_method": "deep_shadows", "shadow_map": {"epsilon": -0.1}})"),
                      "test: lights[0].shadow_map.epsilon: expected a tolerance >= 0, got -0.1");
  REQUIRE_THROWS_WITH(load(R"({"type": "point", "position": [0, 4, 0], "intensity": 1,
                               "shadow_method": "deep_shadows", "shadow_map": {"rays": 4}})"),
                      "test: lights[0].shadow_map.rays: unknown key");
  REQUIRE_THROWS_WITH(
      load(
          R"({"type": "area", "shape": {"type": "quad", "corner": [0, 4, 0], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1]},
               "radiance": 1, "shadow_method": "deep_shadows"})"),
      "test: lights[0].shadow_method: deep_shadows needs a point, spot or directional light; a 'area' light "
      "keeps "
      "ray-traced shadows (shadow_method: ray)");
  // Control: the same light with good knobs loads.
  CHECK_NOTHROW(load(R"({"type": "point", "position": [0, 4, 0], "intensity": 1,
                         "shadow_method": "deep_shadows", "shadow_map": {"resolution": 8, "epsilon": 0}})"));
}
