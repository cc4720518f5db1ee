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
class Pass;
class Medium;
class Sampler;

// The plugin interface version. Bump it whenever a class a plugin derives from or
// calls into (Params, BuildContext, Shape, Material, Texture, Light, Integrator,
// Camera, EmbreeScene, Pass, Medium) changes layout or virtual functions.
// 5: open type categories, passes, declared effects, the medium category, Ray::medium,
// Material::nullSurface, SceneObject's media, curves and instances.
// 6: Light::projection and Light::shadowMethod (the "shadow_method" category).
// 7: MajorantSegment::uniform (segments of constant coefficients: ray marching),
// ShadowMethod::holdsMedia, image passes (BuildContext::addImagePass), Camera::project and
// the camera's shutter, BuildContext::camera.
// 8: WhittedIntegrator in core/integrators/whitted.h, with its surfaceLight() hook.
// 9: the film's Sampler (category "sampler") and SampleStream's pointer to it.
constexpr int kPluginAbiVersion = 9;

// A category of types, by name: "shape", "material", ... The core's categories are
// named below; a plugin may open a category of its own (TypeCategory{"groom"}) and
// register types into it, with no core edit. The name is what a plugin's .types file
// writes before the colon ("shape:torus").
struct TypeCategory {
  std::string name;
  bool operator<(const TypeCategory& o) const { return name < o.name; }
  bool operator==(const TypeCategory& o) const { return name == o.name; }

  static const TypeCategory Shape, Material, Texture, Light, Integrator, Camera, Accelerator, Pass, Medium,
      Sampler;
};
inline const TypeCategory TypeCategory::Shape{"shape"}, TypeCategory::Material{"material"},
    TypeCategory::Texture{"texture"}, TypeCategory::Light{"light"}, TypeCategory::Integrator{"integrator"},
    TypeCategory::Camera{"camera"}, TypeCategory::Accelerator{"accelerator"}, TypeCategory::Pass{"pass"},
    TypeCategory::Medium{"medium"}, TypeCategory::Sampler{"sampler"};
inline const char* categoryName(const TypeCategory& c) {
  return c.name.c_str();
}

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
// Accelerator, Pass, Medium, Sampler). A plugin's own category: LANCER_REGISTER_IN(Base, category, name, factory).
#define LANCER_REGISTER_TYPE(Base, name, factory)                                     \
  static ::lancer::TypeRegistrar<::lancer::Base> LANCER_CONCAT(lancerRegistrar_, __LINE__)( \
      ::lancer::TypeCategory::Base, name, factory)
#define LANCER_REGISTER_IN(Base, category, name, factory)                         \
  static ::lancer::TypeRegistrar<Base> LANCER_CONCAT(lancerRegistrar_, __LINE__)( \
      ::lancer::TypeCategory{category}, name, factory)

// Exactly one file of each plugin library says LANCER_PLUGIN(); it exports the ABI
// version the plugin was compiled against.
#define LANCER_PLUGIN() \
  extern "C" __attribute__((visibility("default"))) int lancer_plugin_abi_version() { return ::lancer::kPluginAbiVersion; }
