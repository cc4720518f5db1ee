// Scene: the built, immutable result of loading. Integrators see this, never JSON.
#pragma once
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/camera/camera.h"
#include "core/geometry/embree_scene.h"
#include "core/geometry/shape.h"
#include "core/lights/light.h"
#include "core/materials/material.h"
#include "core/textures/texture.h"

namespace lancer {

class Integrator;
class Medium;

enum class ShadingMode { Flat, Gouraud, Phong };
enum class PixelFilter { Box, Gaussian };

struct SceneObject {
  std::string name;  // as given, or "objects[i]"
  std::unique_ptr<Shape> shape;
  const Material* material = nullptr;
  ShadingMode shading = ShadingMode::Phong;
  bool visibleToCamera = true;
  bool castsShadows = true;
  uint32_t geomId = 0;
  // The object's `transform`, inverted, as linear maps: world vectors and normals to
  // object space (solid textures, box projections). Identity without a transform.
  Linear3 vectorToObject, normalToObject;
  bool hasTransform = false;
  // The media inside and outside the surface (`interior`, `exterior`; kVacuum when not
  // given). Only when they differ is the surface a medium transition; a ray crossing any
  // other surface keeps the medium it travels in.
  MediumId interior = kVacuum, exterior = kVacuum;
  bool mediumTransition() const { return interior != exterior; }
  // The medium on the far side for a ray crossing the surface; enteringFront: the ray
  // arrives on the side of the outward normal (it goes inside).
  MediumId crossedMedium(bool enteringFront, MediumId current) const {
    return interior == exterior ? current : (enteringFront ? interior : exterior);
  }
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

// One effect of the scene analysis: whether it runs, and why.
struct Effect {
  std::string name;
  bool runs = false;
  std::string why;
};

// What the scene calls for. Integrators test these flags, and the report lists them.
struct Effects {
  std::vector<bool> shadowRays;  // per light
  bool reflection = false, refraction = false, transparency = false;
  bool transparentShadows = false;  // shadow rays must pass transparent surfaces
  bool textures = false, areaLights = false, ambient = false, gouraud = false;
  bool depthOfField = false, emission = false;
  bool rayDifferentials = false;  // a texture or bump in use needs pixel footprints
  bool bump = false;              // a material in use perturbs its normal
  bool alphaCutouts = false;      // a material in use has alpha < 1 somewhere
  bool media = false;             // path tracks the media that objects or the camera name
  std::vector<Effect> list;
};

struct Scene {
  Scene();
  ~Scene();  // out of line: Integrator is incomplete here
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
  // The "media" table in file order; MediumId i > 0 is media[i - 1] (see medium()).
  std::vector<std::unique_ptr<Medium>> media;
  MediumId cameraMedium = kVacuum;  // camera.medium
  const Medium* medium(MediumId id) const { return id == kVacuum ? nullptr : media[id - 1].get(); }
  std::unique_ptr<Camera> camera;
  std::unique_ptr<Integrator> integrator;
  FilmSettings film;
  IntegratorSettings integratorSettings;
  Color background;
  bool robustTriangles = false;  // accelerator.robust (embree)
  Effects effects;
  std::map<std::string, std::set<std::string>> plugins;  // plugin -> types used
  std::vector<std::string> notes;
  std::map<std::string, double> phaseSeconds;  // parse, plugins, build, ...
  std::vector<std::string> phaseOrder;
};

}  // namespace lancer
