// Scene: the built, immutable result of loading. Integrators see this, never JSON.
#pragma once
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/camera/camera.h"
#include "core/effects/effects.h"
#include "core/geometry/embree_scene.h"
#include "core/geometry/shape.h"
#include "core/lights/light.h"
#include "core/materials/material.h"
#include "core/passes/pass.h"
#include "core/textures/texture.h"

namespace lancer {

enum class ShadingMode { Flat, Gouraud, Phong };
enum class PixelFilter { Box, Gaussian };

struct SceneObject {
  std::string name;  // as given, or "objects[i]"
  std::shared_ptr<Shape> shape;
  const Material* material = nullptr;
  ShadingMode shading = ShadingMode::Phong;
  bool visibleToCamera = true;
  bool castsShadows = true;
  uint32_t geomId = 0;
  // The object's `transform`, inverted, as linear maps: world vectors and normals to
  // object space (solid textures, box projections). Identity without a transform.
  Linear3 vectorToObject, normalToObject;
  bool hasTransform = false;
};

struct FilmSettings {
  int width = 512, height = 512, spp = 16;
  uint64_t seed = 0;
  PixelFilter filter = PixelFilter::Box;
  bool jitter = true;  // false: every sample at the pixel centre (analytic tests)
  std::vector<std::string> aovs{"albedo", "normal", "depth"};
  int crop[4] = {0, 0, 0, 0};  // x0, y0, x1, y1 (exclusive); all zero: whole image
  bool hasCrop = false;
  std::string view = "standard";
};

struct IntegratorSettings {
  std::string type = "whitted";
  int maxDepth = 8;
  float minContribution = 0.001f;
};

struct Scene {
  Scene();
  virtual ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  std::string name;        // the file as named on the command line, or "<dict>"
  std::string hash;        // of the canonical JSON, for image metadata
  nlohmann::ordered_json json;  // the scene as loaded (after --set overrides)
  std::unique_ptr<EmbreeScene> embree;        // always built: shapes attach to it
  std::unique_ptr<Accelerator> pluginAccelerator;  // when the scene asks for another one
  const Accelerator* accelerator = nullptr;   // what integrators trace: one of the two
  std::vector<SceneObject> objects;  // index = Embree geometry id
  std::vector<std::unique_ptr<Light>> lights;
  std::vector<std::unique_ptr<Material>> materials;
  std::vector<std::unique_ptr<Texture>> textures;
  // Work before the image, in the order it runs (the scene's "passes", then those parts
  // require), and its results by name: filled by render() before the first tile.
  std::vector<std::unique_ptr<Pass>> passes;
  mutable PassResults passResults;
  std::vector<std::filesystem::path> inputFiles;  // every file the scene read (cache keys)
  int frame = 0;
  std::unique_ptr<Camera> camera;
  FilmSettings film;
  IntegratorSettings integratorSettings;
  Color background;
  bool robustTriangles = false;  // accelerator.robust (embree)
  // The scene analysis (core/analysis/): which effects run, and per light whether it
  // casts shadow rays.
  Effects effects;
  std::vector<uint8_t> shadowRays;
  std::map<std::string, std::set<std::string>> plugins;  // plugin -> types used
  std::vector<std::string> notes;
  std::map<std::string, double> phaseSeconds;  // parse, plugins, build, ...
  std::vector<std::string> phaseOrder;
};

}  // namespace lancer
