// Where lancer finds its own files at run time. Everything is located relative to
// the core shared library itself, so a build tree and an installed tree both work
// without configuration: <libdir>/lancer/plugins/ and <libdir>/lancer/ocio/.
#pragma once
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

}  // namespace lancer
