// The registry of named types. Every scene "type" string resolves here to a factory
// that builds the object from its Params. The core's own types and the plugins' types
// register the same way, each from its own file:
//
//   LANCER_REGISTER_TYPE(Texture, "checker", makeChecker);
//
// A plugin's registrations run when its library is loaded; the loader holds them as
// pending until the library has passed its ABI check, then commits them.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace lancer {

class Params;
class BuildContext;
class Shape;
class Material;
class Texture;
class Light;
class Integrator;
class Camera;
class Accelerator;
class Medium;

// The plugin interface version. Bump it whenever a class a plugin derives from or
// calls into (Params, BuildContext, Shape, Material, Texture, Light, Integrator,
// Camera, Medium, EmbreeScene, Ray, Scene) changes layout or virtual functions.
// 4: the medium category, Ray::medium, Material::nullSurface, SceneObject's media.
constexpr int kPluginAbiVersion = 4;

enum class TypeCategory { Shape, Material, Texture, Light, Integrator, Camera, Accelerator, Medium };
const char* categoryName(TypeCategory c);

template <typename T>
using Factory = std::function<std::unique_ptr<T>(const Params&, BuildContext&)>;

class Registry {
 public:
  static Registry& global();

  // Called by the registration macro (static initialisers).
  void add(TypeCategory category, const std::string& name, std::shared_ptr<void> factory);

  bool has(TypeCategory category, const std::string& name) const;
  // The plugin that provided a type ("" for the core).
  std::string providerOf(TypeCategory category, const std::string& name) const;
  std::vector<std::string> names(TypeCategory category) const;

  template <typename T>
  const Factory<T>* find(TypeCategory category, const std::string& name) const {
    return static_cast<const Factory<T>*>(findRaw(category, name));
  }

  // Plugin loading: registrations between begin and commit/discard are held back.
  void beginPlugin(const std::string& pluginName);
  void commitPlugin();
  void discardPlugin();

 private:
  struct Entry {
    std::shared_ptr<void> factory;
    std::string provider;
  };
  struct Pending {
    TypeCategory category;
    std::string name;
    std::shared_ptr<void> factory;
  };
  const void* findRaw(TypeCategory category, const std::string& name) const;

  mutable std::mutex mutex_;
  std::map<std::pair<TypeCategory, std::string>, Entry> entries_;
  std::string loadingPlugin_;
  bool loading_ = false;
  std::vector<Pending> pending_;
};

template <typename T>
struct TypeRegistrar {
  TypeRegistrar(TypeCategory category, const char* name, Factory<T> factory) {
    Registry::global().add(category, name, std::make_shared<Factory<T>>(std::move(factory)));
  }
};

}  // namespace lancer

#define LANCER_CONCAT_INNER(a, b) a##b
#define LANCER_CONCAT(a, b) LANCER_CONCAT_INNER(a, b)
// Registers `factory` (callable as std::unique_ptr<Base>(const Params&, BuildContext&))
// under `name` in the category of Base (Shape, Material, Texture, Light, Integrator, Camera,
// Accelerator, Medium).
#define LANCER_REGISTER_TYPE(Base, name, factory)                                     \
  static ::lancer::TypeRegistrar<::lancer::Base> LANCER_CONCAT(lancerRegistrar_, __LINE__)( \
      ::lancer::TypeCategory::Base, name, factory)

// Exactly one file of each plugin library says LANCER_PLUGIN(); it exports the ABI
// version the plugin was compiled against.
#define LANCER_PLUGIN() \
  extern "C" __attribute__((visibility("default"))) int lancer_plugin_abi_version() { return ::lancer::kPluginAbiVersion; }
