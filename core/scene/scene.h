// Scene: the built, immutable result of loading. Integrators see this, never JSON.
#pragma once
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "core/camera/camera.h"
#include "core/effects/effects.h"
#include "core/geometry/embree_scene.h"
#include "core/geometry/shape.h"
#include "core/lights/light.h"
#include "core/materials/material.h"
#include "core/passes/image_pass.h"
#include "core/passes/pass.h"
#include "core/plugin/asset_cache.h"
#include "core/sampling/sample_stream.h"
#include "core/textures/texture.h"

namespace lancer {

class Medium;

enum class ShadingMode { Flat, Gouraud, Phong };
enum class PixelFilter { Box, Gaussian };

struct SceneObject {
  std::string name;  // as given, or "objects[i]"
  std::string path;  // where it was declared: "objects[2]", "prototypes.tree[0]" (messages)
  std::string type;  // its "type": "mesh", "test_curves", "instance"
  std::shared_ptr<Shape> shape;
  const Material* material = nullptr;
  ShadingMode shading = ShadingMode::Phong;
  bool visibleToCamera = true;
  bool castsShadows = true;
  // The visibility mask its surfaces carry in Embree: every object is seen by secondary
  // rays, camera and shadow rays as its keys say.
  uint32_t rayMask() const {
    return kSecondaryRayMask | (visibleToCamera ? kCameraRayMask : 0u) | (castsShadows ? kShadowRayMask : 0u);
  }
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
  // An instance ("type": "instance", core/scene/instances.h) has no surface and no
  // material of its own: it holds one object per object of its prototype (index = that
  // object's geometry id in the prototype's Embree scene), with the prototype object's
  // material and a shape that carries the instance's transform. Empty otherwise.
  std::vector<SceneObject> instanced;
};

// A prototype ("prototypes": {"tree": [objects...]}): objects built once into an Embree
// scene of their own, which instance objects place.
struct Prototype {
  std::string name;
  std::unique_ptr<EmbreeScene> embree;
  std::vector<SceneObject> objects;  // index = geometry id in embree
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
  std::string sampler;  // film.sampler, as named (Scene::sampler is the object)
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

  std::string name;                                // the file as named on the command line, or "<dict>"
  std::string hash;                                // of the canonical JSON, for image metadata
  nlohmann::ordered_json json;                     // the scene as loaded (after --set overrides)
  std::unique_ptr<EmbreeScene> embree;             // always built: shapes attach to it
  std::unique_ptr<Accelerator> pluginAccelerator;  // when the scene asks for another one
  const Accelerator* accelerator = nullptr;        // what integrators trace: one of the two
  std::vector<SceneObject> objects;                // index = Embree geometry id
  std::vector<std::unique_ptr<Prototype>> prototypes;
  int frame = 0;  // the frame being rendered ("frame", --frame)
  std::vector<std::unique_ptr<Light>> lights;
  std::vector<std::unique_ptr<Material>> materials;
  std::vector<std::unique_ptr<Texture>> textures;
  // Work before the image, in the order it runs (the scene's "passes", then those parts
  // require), and its results by name: filled by render() before the first tile.
  std::vector<std::unique_ptr<Pass>> passes;
  mutable PassResults passResults;
  // Work after the tiles that adds light into the image (core/passes/image_pass.h), in the
  // order the parts gave it while they were built.
  std::vector<std::shared_ptr<const ImagePass>> imagePasses;
  std::vector<std::filesystem::path> inputFiles;  // every file the scene read (cache keys)
  std::vector<AssetUse> assets;                   // the files read through the AssetCache, and whether reused
  // The "media" table in file order; MediumId i > 0 is media[i - 1] (see medium()).
  std::vector<std::unique_ptr<Medium>> media;
  MediumId cameraMedium = kVacuum;  // camera.medium
  const Medium* medium(MediumId id) const { return id == kVacuum ? nullptr : media[id - 1].get(); }
  std::unique_ptr<Camera> camera;
  std::unique_ptr<Sampler> sampler;  // film.sampler; render() prepares it for its spp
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

  // The object a hit lies on: objects[geomId], or for a hit on an instance, the
  // instanced object of the prototype (its shape gives world-space hits).
  const SceneObject& objectOf(const RayHit& hit) const {
    if (hit.instId == RayHit::kNoInstance) return objects[hit.geomId];
    return objects[hit.instId].instanced[hit.geomId];
  }
  // Every object with a surface: the objects, each instance replaced by its instanced objects.
  template <typename F>
  void forEachSurface(F&& f) const {
    for (const SceneObject& o : objects) {
      if (o.type != "instance") f(o);
      for (const SceneObject& i : o.instanced) f(i);
    }
  }
};

}  // namespace lancer
