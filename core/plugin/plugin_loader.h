// Finds and loads plugin libraries on first use of one of their types.
//
// Each plugin folder holds NAME.so and NAME.types (written by the build), the list of
// "category:type" names the library provides. The loader reads only these lists until
// a scene names a type that the registry does not have; then it dlopens that one
// library, checks lancer_plugin_abi_version() against kPluginAbiVersion, and commits
// the library's registrations. Nothing is loaded for a scene that names no plugin type.
#pragma once
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "core/plugin/registry.h"

namespace lancer {

class PluginLoader {
 public:
  static PluginLoader& global();

  // Makes the type available, loading its plugin if needed. Returns the providing
  // plugin's name ("" for a core type). Throws Error("WHERE: unknown texture type 'x'")
  // or a message naming the missing or mismatched library.
  std::string require(TypeCategory category, const std::string& type, const std::string& where);

  // Plugins loaded so far in this process.
  std::vector<std::string> loaded() const;

 private:
  struct Manifest {
    std::string plugin;
    std::string library;  // full path of the .so
  };
  void scanManifests();
  void load(const std::string& plugin, const std::string& library, const std::string& where);

  mutable std::mutex mutex_;
  bool scanned_ = false;
  std::map<std::pair<TypeCategory, std::string>, Manifest> manifests_;
  std::vector<std::string> loaded_;
};

}  // namespace lancer
