#include "plugins/textures/color_spaces.h"

#include <OpenColorIO/OpenColorIO.h>

#include <filesystem>
#include <memory>
#include <mutex>

#include "core/error.h"
#include "core/paths.h"

namespace lancer::textures {

namespace {

namespace OCIO = OCIO_NAMESPACE;

struct LoadedConfig {
  ColorSpaceInfo info;
  OCIO::ConstConfigRcPtr config;
};

std::string oneLine(const std::string& text) {
  std::string out;
  for (char c : text) out += (c == '\n' || c == '\r') ? ' ' : c;
  return out;
}

// The config of the current ocioConfigPath(); reloaded if that path changes (tests set
// LANCER_OCIO_CONFIG). The returned pointer stays valid while the path does not change.
std::shared_ptr<const LoadedConfig> loadedConfig() {
  static std::mutex mutex;
  static std::shared_ptr<const LoadedConfig> cached;
  std::lock_guard<std::mutex> lock(mutex);
  const std::string path = ocioConfigPath().string();
  if (cached && cached->info.configPath == path) return cached;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(path + ": OCIO config not found (set LANCER_OCIO_CONFIG to override)");
  auto loaded = std::make_shared<LoadedConfig>();
  try {
    loaded->config = OCIO::Config::CreateFromFile(path.c_str());
    loaded->config->validate();
  } catch (const OCIO::Exception& e) {
    throw Error(path + ": invalid OCIO config: " + oneLine(e.what()));
  }
  loaded->info.configPath = path;
  auto linear = loaded->config->getColorSpace(OCIO::ROLE_SCENE_LINEAR);
  if (!linear) throw Error(path + ": the OCIO config has no scene_linear role");
  loaded->info.linear = linear->getName();
  for (int i = 0; i < loaded->config->getNumColorSpaces(); ++i)
    loaded->info.names.push_back(loaded->config->getColorSpaceNameByIndex(i));
  cached = loaded;
  return cached;
}

}  // namespace

ColorSpaceInfo colorSpaces() {
  return loadedConfig()->info;
}

std::string canonicalColorSpace(const std::string& name) {
  if (name.empty()) return "";
  auto loaded = loadedConfig();
  auto space = loaded->config->getColorSpace(name.c_str());  // names, aliases and roles
  return space ? std::string(space->getName()) : std::string();
}

bool isDataColorSpace(const std::string& canonical) {
  auto loaded = loadedConfig();
  auto space = loaded->config->getColorSpace(canonical.c_str());
  return space && space->isData();
}

std::string colorSpaceList() {
  std::string list;
  for (const std::string& name : colorSpaces().names) list += (list.empty() ? "" : ", ") + name;
  return list;
}

}  // namespace lancer::textures
