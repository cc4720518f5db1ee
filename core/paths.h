// Where lancer finds its own files at run time. Everything is located relative to
// the core shared library itself, so a build tree and an installed tree both work
// without configuration: <libdir>/lancer/plugins/ and <libdir>/lancer/ocio/.
#pragma once
#include <cctype>
#include <filesystem>
#include <string>
#include <vector>

namespace lancer {

// Folder that holds liblancer_core.so.
std::filesystem::path coreLibraryDir();
// Plugin search folders: $LANCER_PLUGIN_PATH (colon-separated) first, then <libdir>/lancer/plugins.
std::vector<std::filesystem::path> pluginSearchPath();
// The shipped OCIO config, or $LANCER_OCIO_CONFIG when set.
std::filesystem::path ocioConfigPath();

// A file name's extension with its dot, in lower case (".png"; "" for "x", "x." and ".hidden"),
// by which readers and writers choose a format. (Inline: the stand-alone fuzz targets of
// the readers link no core source but the readers'.)
inline std::string lowercaseExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == "." ? std::string() : ext;
}

}  // namespace lancer
