// Small helpers shared by the C++ tests: objects built from small JSON dicts.
#pragma once
#include <memory>

#include "core/scene/build_context.h"
#include "core/scene/scene_loader.h"

namespace lancer::test {

inline Json json(const char* text) { return Json::parse(text); }

// Builds one object of a category from a dict, as the scene loader would.
template <typename T>
std::unique_ptr<T> build(TypeCategory category, const Json& dict) {
  static BuildContext context("test", LANCER_SOURCE_DIR);
  return context.create<T>(category, Params(dict, "test", "x"));
}

inline std::unique_ptr<Scene> scene(const char* text) {
  return loadSceneJson(Json::parse(text), "test", LANCER_SOURCE_DIR);
}

}  // namespace lancer::test
