// Reading media from the scene, kept apart from the loader, which calls these in a few
// lines (see docs/scene_format.md, "Media"):
//
//   "media":   {"fog": {"type": "homogeneous", "sigma_a": 0.1, "sigma_s": 0.9}},
//   "camera":  {"type": "perspective", "...": "...", "medium": "fog"},
//   "objects": [{"type": "sphere", "material": "null", "interior": "fog"},
//               {"type": "sphere", "material": "glass", "interior": "ink", "exterior": "fog"}]
//
// A medium name is resolved to its MediumId (1 + its index in the table); an unknown name
// is an error with its JSON path. "null" is the built-in null material.
#pragma once
#include "core/scene/scene.h"

namespace lancer {

class Params;
class BuildContext;

constexpr const char* kNullMaterialName = "null";

// Builds the "media" table (through the registry, category medium) into scene.media, and
// refuses a material named "null" (the name is taken by the built-in).
void readMedia(const Params& root, BuildContext& context, Scene& scene);
// An object's `interior` and `exterior`.
void readObjectMedia(const Params& object, const Scene& scene, SceneObject& out);
// camera.medium.
MediumId readCameraMedium(const Params& camera, const Scene& scene);
// The built-in null material, added to scene.materials on first use.
const Material* nullMaterial(Scene& scene);

}  // namespace lancer
