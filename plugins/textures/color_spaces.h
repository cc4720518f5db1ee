// The colour spaces an image texture may be in: those of the OCIO config lancer ships
// (core/color/config.ocio, found at run time by lancer::ocioConfigPath(), or
// $LANCER_OCIO_CONFIG), by name, alias or role. Lookups read linear data, so a file in any
// other non-data space is converted once, when it is pre-converted (texture_cache.h).
#pragma once
#include <string>
#include <vector>

namespace lancer::textures {

struct ColorSpaceInfo {
  std::string configPath;
  std::string linear;              // the config's scene_linear space (lancer's working space)
  std::vector<std::string> names;  // every space, in the config's order
};

// The config's spaces; loaded once per config path. Throws Error("CONFIG: message").
ColorSpaceInfo colorSpaces();

// The canonical name of a space the config knows by that name, alias or role (OCIO's
// lookup, case-insensitive); "" if it knows none.
std::string canonicalColorSpace(const std::string& name);

// True for a data space (isdata: true, e.g. "Raw"): never converted.
bool isDataColorSpace(const std::string& canonical);

// "A, B, C": the names for messages.
std::string colorSpaceList();

}  // namespace lancer::textures
