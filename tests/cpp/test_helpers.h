// Small helpers shared by the C++ tests: objects built from small JSON dicts.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "core/geometry/solid.h"
#include "core/loader/scene_loader.h"
#include "core/plugin/build_context.h"

namespace lancer::test {

inline Json json(const char* text) { return Json::parse(text); }

// The test plugins (test_curves, ...) live outside the default plugin path, and the loader
// reads its search path once per process: a test file that uses them puts their folder
// first before any test runs, with `const bool kTestPlugins = test::putTestPluginsFirst();`.
inline bool putTestPluginsFirst() {
  static const bool done = [] {
    const char* dir = std::getenv("LANCER_TEST_PLUGIN_DIR");
    std::string path = dir ? dir : LANCER_BINARY_DIR "/tests/plugins";
    if (const char* old = std::getenv("LANCER_PLUGIN_PATH")) path += std::string(":") + old;
    ::setenv("LANCER_PLUGIN_PATH", path.c_str(), 1);
    return true;
  }();
  return done;
}

// Builds one object of a category from a dict, as the scene loader would.
template <typename T>
std::unique_ptr<T> build(TypeCategory category, const Json& dict) {
  static BuildContext context("test", LANCER_SOURCE_DIR);
  return context.create<T>(category, Params(dict, "test", "x"));
}

// One ray's closest hit, with the SurfaceHit of the shape it hit.
struct Hit {
  bool hit = false;
  float t = 0;
  SurfaceHit s;
};

// Traces (o, d) against `embree`; shapeOf(geomId) names the shape that owns a hit.
template <typename ShapeOf>
Hit trace(const EmbreeScene& embree, ShapeOf shapeOf, Vec3f o, Vec3f d, float tMin, uint32_t mask) {
  Ray r;
  r.origin = o;
  r.direction = d;
  r.tMin = tMin;
  r.mask = mask;
  RayHit rh;
  Hit h;
  if (!embree.intersect(r, rh)) return h;
  h.hit = true;
  h.t = rh.t;
  h.s = shapeOf(rh.geomId).surfaceHit(r, rh);
  shapeOf(rh.geomId).addDerivatives(rh, h.s);
  return h;
}

// One shape built from a dict, alone in its own committed Embree scene.
struct AttachedShape {
  std::unique_ptr<Shape> shape;
  std::unique_ptr<EmbreeScene> embree;
  const Solid& solid() const { return *shape->solid(); }
};

inline AttachedShape attach(const std::string& object, bool robust = false) {
  AttachedShape b;
  b.shape = build<Shape>(TypeCategory::Shape, Json::parse(object));
  b.embree = std::make_unique<EmbreeScene>(robust);
  b.shape->attach(*b.embree, ~0u);
  b.embree->commit();
  return b;
}

// Pearson's chi-square of `observed` against `expected` counts, cells with fewer than 5
// expected samples pooled into one (the test's condition); samples in the pool where
// almost none are expected make it fail outright. Returns the Wilson-Hilferty z-score
// (about N(0, 1) for a correct sampler) and the degrees of freedom.
struct ChiSquare {
  double z = 0;
  int dof = 0;
};
inline ChiSquare chiSquare(const std::vector<double>& observed, const std::vector<double>& expected) {
  double stat = 0, pooledO = 0, pooledE = 0;
  int categories = 0;
  for (size_t b = 0; b < observed.size(); ++b) {
    if (expected[b] < 5) {
      pooledO += observed[b];
      pooledE += expected[b];
      continue;
    }
    stat += (observed[b] - expected[b]) * (observed[b] - expected[b]) / expected[b];
    ++categories;
  }
  if (pooledE >= 5) {
    stat += (pooledO - pooledE) * (pooledO - pooledE) / pooledE;
    ++categories;
  } else if (pooledO > 20) {
    stat += 1e9;  // samples where the pdf says there should be (almost) none
  }
  ChiSquare r;
  r.dof = std::max(1, categories - 1);
  double k = r.dof;
  r.z = (std::cbrt(stat / k) - (1 - 2 / (9 * k))) / std::sqrt(2 / (9 * k));
  return r;
}

inline std::unique_ptr<RenderScene> scene(const char* text) {
  return loadSceneJson(Json::parse(text), "test", LANCER_SOURCE_DIR);
}

}  // namespace lancer::test
