// BuildContext: what a factory may use while it builds its object from Params: paths
// relative to the scene, the scene's textures, the frame being rendered, the creation of
// nested typed objects (an area light's shape, a CSG tree's leaves) through the
// registry, and the passes a part requires (a light's deep shadow map). It belongs to
// the base layer: it knows the parts only by forward declaration.
#pragma once
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/math/vec.h"
#include "core/params/params.h"
#include "core/plugin/asset_cache.h"
#include "core/plugin/memory_budget.h"
#include "core/plugin/plugin_loader.h"
#include "core/plugin/registry.h"

namespace lancer {

class Texture;
class Shape;
class Camera;
class ImagePass;
struct Prototype;

// An object that a factory asks the scene to add besides itself (an area light's
// visible emitting surface).
struct EmitterObject {
  std::shared_ptr<Shape> shape;  // shared: Shape is incomplete in this base-layer header
  Color radiance;
  bool twoSided = false;
  std::string name;
};

class BuildContext {
 public:
  // memoryLimit: bytes the scene may take (0: defaultMemoryLimit()).
  BuildContext(std::string sceneName, std::filesystem::path baseDir, uint64_t memoryLimit = 0)
      : sceneName_(std::move(sceneName)), baseDir_(std::move(baseDir)), memory_(memoryLimit) {}

  const std::string& sceneName() const { return sceneName_; }
  // The file named by params[key], relative to the scene; an Error if it does not exist.
  // Every file resolved is recorded (cache keys of passes name the files a scene read).
  std::filesystem::path resolveFile(const Params& params, const std::string& key) const;
  const std::vector<std::filesystem::path>& resolvedFiles() const { return resolvedFiles_; }
  // An asset read from the file params[key] names, through the process's AssetCache
  // (core/plugin/asset_cache.h): a file that an earlier scene of this process read, unchanged,
  // is not read again. `kind` names what is read ("mesh"), `variant` what else the reader
  // took (grid names); bytes(value) is its size in memory. read(path) returns the value;
  // an Error inside the file ("meshes/x.obj:3: ...") gets the scene's file and the key's
  // JSON path in front (a KeyedError: its own key's), so that a scene naming several files
  // says which object's file is wrong.
  template <typename T, typename Read, typename Bytes>
  std::shared_ptr<const T> readAsset(const Params& params, const std::string& key, const std::string& kind,
                                     const std::string& variant, Read&& read, Bytes&& bytes) {
    std::filesystem::path path = resolveFile(params, key);
    bool reused = false;
    std::shared_ptr<const T> value;
    try {
      value = AssetCache::global().get<T>(
          kind, path, variant, [&] { return std::shared_ptr<const T>(std::make_shared<T>(read(path))); },
          bytes, &reused);
    } catch (const KeyedError& e) {
      params.fail(e.key, e.what());
    } catch (const Error& e) {
      params.fail(key, e.what());
    }
    assets_.push_back({kind, params.string(key), reused});
    return value;
  }
  const std::vector<AssetUse>& assets() const { return assets_; }

  // A pass this part needs, built by the loader after every object as if the scene had
  // listed it in "passes". `spec` is its JSON ({"type": ..., keys}); `name` is the name
  // its result is kept under (parts read it back with scene.passResults.find<T>(name)).
  // Requiring the same name twice builds it once.
  void requirePass(const std::string& name, Json spec, const std::string& requiredBy);
  struct RequiredPass {
    std::string name;
    Json spec;
    std::string requiredBy;  // the JSON path of the part, for messages
  };
  const std::vector<RequiredPass>& requiredPasses() const { return requiredPasses_; }

  // Builds an object of a category from params["type"] (loading its plugin if needed)
  // and rejects the keys the factory did not read.
  template <typename T>
  std::unique_ptr<T> create(TypeCategory category, const Params& params) {
    std::string type = params.string("type");
    std::string where = params.file() + ": " + params.pathOf("type");
    std::string plugin = PluginLoader::global().require(category, type, where);
    if (!plugin.empty()) pluginTypes_[plugin].insert(type);
    const Factory<T>* factory = Registry::global().find<T>(category, type);
    std::unique_ptr<T> object = (*factory)(params, *this);
    params.finish();
    return object;
  }

  // The same for a type named by another key than "type" (a light's "shadow_method"):
  // the factory reads `params`, whose unread keys the owner's own create() checks. The
  // factory may return null (a category's built-in default, the shadow method "ray").
  template <typename T>
  std::unique_ptr<T> createNamed(TypeCategory category, const Params& params, const std::string& key) {
    std::string type = params.string(key);
    std::string plugin =
        PluginLoader::global().require(category, type, params.file() + ": " + params.pathOf(key));
    if (!plugin.empty()) pluginTypes_[plugin].insert(type);
    return (*Registry::global().find<T>(category, type))(params, *this);
  }

  // Reserves `bytes` of the scene's memory budget for `what` before a factory allocates
  // it; an Error at params' key ("" for the object itself) when it would not fit
  // (core/plugin/memory_budget.h). Every plugin that builds something large asks here,
  // so one limit covers the film, meshes, subdivisions and grids together.
  void reserveMemory(const Params& params, const std::string& key, uint64_t bytes, const std::string& what) {
    memory_.reserve(bytes, what, params, key);
  }
  const MemoryBudget& memory() const { return memory_; }

  void setTexture(const std::string& name, const Texture* texture) { textures_[name] = texture; }
  const Texture* texture(const Params& params, const std::string& key, const std::string& name) const;

  // The prototypes built so far (core/scene/instances.h), by name; null when unknown.
  void setPrototype(const std::string& name, Prototype* prototype) { prototypes_[name] = prototype; }
  Prototype* prototype(const std::string& name) const {
    auto it = prototypes_.find(name);
    return it == prototypes_.end() ? nullptr : it->second;
  }
  std::vector<std::string> prototypeNames() const {
    std::vector<std::string> names;
    for (const auto& entry : prototypes_) names.push_back(entry.first);
    return names;
  }

  // The frame being rendered (the scene's "frame", --frame on the command line; default
  // 0): particle systems, growth and animation read it here.
  int frame() const { return frame_; }
  void setFrame(int frame) { frame_ = frame; }

  void addEmitter(EmitterObject object) { emitters_.push_back(std::move(object)); }
  std::vector<EmitterObject> takeEmitters() { return std::move(emitters_); }

  // The scene's camera, built (with the film's resolution) before the media and the
  // objects: for parts that depend on the view (a particle system's births per screen
  // area). Null only while the camera itself is built.
  const Camera* camera() const { return camera_; }
  void setCamera(const Camera* camera) { camera_ = camera; }

  // Work after the tiles that this part adds into the image (core/passes/image_pass.h),
  // run in the order given. The pass's name and type are the caller's to set.
  void addImagePass(std::shared_ptr<const ImagePass> pass) { imagePasses_.push_back(std::move(pass)); }
  std::vector<std::shared_ptr<const ImagePass>> takeImagePasses() { return std::move(imagePasses_); }

  // Remarks for the render report ("sphere 'ball': gouraud falls back to phong").
  void note(const std::string& text) { notes_.push_back(text); }
  const std::vector<std::string>& notes() const { return notes_; }
  // Plugin name -> the types of it this scene used.
  const std::map<std::string, std::set<std::string>>& pluginTypes() const { return pluginTypes_; }

 private:
  std::string sceneName_;
  std::filesystem::path baseDir_;
  mutable std::vector<std::filesystem::path> resolvedFiles_;
  std::vector<RequiredPass> requiredPasses_;
  std::vector<AssetUse> assets_;
  std::map<std::string, const Texture*> textures_;
  std::map<std::string, Prototype*> prototypes_;
  int frame_ = 0;
  MemoryBudget memory_;
  std::vector<EmitterObject> emitters_;
  const Camera* camera_ = nullptr;
  std::vector<std::shared_ptr<const ImagePass>> imagePasses_;
  std::vector<std::string> notes_;
  std::map<std::string, std::set<std::string>> pluginTypes_;
};

}  // namespace lancer
