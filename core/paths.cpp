#include "paths.h"

#include <dlfcn.h>

#include <cstdlib>
#include <sstream>

namespace lancer {

std::filesystem::path coreLibraryDir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&coreLibraryDir), &info) && info.dli_fname)
    return std::filesystem::absolute(info.dli_fname).parent_path();
  return std::filesystem::current_path();
}

std::vector<std::filesystem::path> pluginSearchPath() {
  std::vector<std::filesystem::path> dirs;
  if (const char* env = std::getenv("LANCER_PLUGIN_PATH")) {
    std::stringstream list(env);
    std::string dir;
    while (std::getline(list, dir, ':'))
      if (!dir.empty()) dirs.emplace_back(dir);
  }
  dirs.push_back(coreLibraryDir() / "lancer" / "plugins");
  return dirs;
}

std::filesystem::path ocioConfigPath() {
  if (const char* env = std::getenv("LANCER_OCIO_CONFIG")) return env;
  return coreLibraryDir() / "lancer" / "ocio" / "config.ocio";
}

}  // namespace lancer
