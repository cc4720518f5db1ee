#include "core/plugin/plugin_loader.h"

#include <dlfcn.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/paths.h"

namespace lancer {

namespace {

// Any lower-case name: the core's categories and those plugins open.
bool parseCategory(const std::string& text, TypeCategory& out) {
  if (text.empty() || text.find_first_not_of("abcdefghijklmnopqrstuvwxyz_") != std::string::npos)
    return false;
  out = TypeCategory{text};
  return true;
}

}  // namespace

PluginLoader& PluginLoader::global() {
  static PluginLoader loader;
  return loader;
}

void PluginLoader::scanManifests() {
  if (scanned_) return;
  scanned_ = true;
  namespace fs = std::filesystem;
  for (const fs::path& dir : pluginSearchPath()) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir, ec))
      if (entry.path().extension() == ".types") files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& file : files) {
      std::ifstream in(file);
      std::string line;
      std::string plugin = file.stem().string();
      while (std::getline(in, line)) {
        auto colon = line.find(':');
        TypeCategory category;
        if (colon == std::string::npos || !parseCategory(line.substr(0, colon), category)) continue;
        auto key = std::make_pair(category, line.substr(colon + 1));
        // Earlier folders of the search path win, as with PATH.
        manifests_.emplace(key, Manifest{plugin, (file.parent_path() / (plugin + ".so")).string()});
      }
    }
  }
}

std::string PluginLoader::require(TypeCategory category, const std::string& type,
                                  const std::string& where) {
  Registry& registry = Registry::global();
  if (registry.has(category, type)) return registry.providerOf(category, type);
  std::lock_guard lock(mutex_);
  scanManifests();
  auto it = manifests_.find({category, type});
  if (it == manifests_.end()) {
    // Embree is the built-in accelerator and has no factory.
    std::string known = category == TypeCategory::Accelerator ? "embree" : "";
    for (const std::string& n : registry.names(category)) known += (known.empty() ? "" : ", ") + n;
    for (const auto& [key, manifest] : manifests_)
      if (key.first == category && !registry.has(category, key.second)) known += (known.empty() ? "" : ", ") + key.second;
    // The name is the scene's: a control byte in it would reach the terminal raw.
    std::string shown = type;
    for (char& c : shown)
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
    throw Error(where + ": unknown " + categoryName(category) + " type '" + shown + "' (known: " + known +
                ")");
  }
  load(it->second.plugin, it->second.library, where);
  if (!registry.has(category, type))
    throw Error(where + ": plugin '" + it->second.plugin + "' (" + it->second.library +
                ") lists " + categoryName(category) + " type '" + type + "' but does not register it");
  return it->second.plugin;
}

void PluginLoader::load(const std::string& plugin, const std::string& library, const std::string& where) {
  if (std::find(loaded_.begin(), loaded_.end(), plugin) != loaded_.end()) return;
  std::string prefix = where + ": plugin '" + plugin + "': ";
  if (!std::filesystem::exists(library)) throw Error(prefix + "library missing: " + library);
  Registry& registry = Registry::global();
  registry.beginPlugin(plugin);
  void* handle = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    registry.discardPlugin();
    throw Error(prefix + "cannot load: " + dlerror());
  }
  using AbiFunction = int (*)();
  auto abi = reinterpret_cast<AbiFunction>(dlsym(handle, "lancer_plugin_abi_version"));
  if (!abi) {
    registry.discardPlugin();
    dlclose(handle);
    throw Error(prefix + library + " is not a lancer plugin (no lancer_plugin_abi_version)");
  }
  int version = abi();
  if (version != kPluginAbiVersion) {
    registry.discardPlugin();
    // Not unloaded: its static objects registered factories we discarded, but unloading
    // a library whose destructors were built for another ABI is not safe either.
    throw Error(prefix + library + " was built for plugin ABI " + std::to_string(version) +
                ", this lancer has ABI " + std::to_string(kPluginAbiVersion) + "; rebuild the plugin");
  }
  registry.commitPlugin();
  loaded_.push_back(plugin);
}

std::vector<std::string> PluginLoader::loaded() const {
  std::lock_guard lock(mutex_);
  return loaded_;
}

}  // namespace lancer
