// Loading: JSON text -> typed, validated, built Scene with its integrator, in the stages
// of DESIGN.md: parse, resolve types (loading only the plugins named), build, analyse
// effects. The loader is the top layer: it includes everything, nothing includes it
// but the front ends (command line, Python, benchmarks). It runs no pass.
// Every error is one line naming the file and the JSON path (or file and line).
#pragma once
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/params/json_text.h"  // parseJsonText, for the front ends
#include "core/render/render_scene.h"

namespace lancer {

// The scene format version this lancer reads.
constexpr int kSceneFormatVersion = 1;
// The largest scene file read (its text is held in memory while it parses).
constexpr uintmax_t kMaxSceneFileBytes = uintmax_t(1) << 30;

// overrides: "film.width=256", "objects[1].radius=0.5" (the value is JSON, or a bare string).
// maxMemory: the bytes the scene may take (the film, meshes, subdivisions; 0: 80% of
// MemTotal, core/plugin/memory_budget.h); a scene that would need more fails while it is
// built, before the allocation, naming the JSON path of what does not fit.
std::unique_ptr<RenderScene> loadSceneFile(const std::string& path,
                                           const std::vector<std::string>& overrides = {},
                                           uint64_t maxMemory = 0);
// A scene given as JSON (built in C++, unchecked): paths inside are relative to baseDir;
// messages name `name`. It is checked first (checkJsonValues).
std::unique_ptr<RenderScene> loadSceneJson(nlohmann::ordered_json json, const std::string& name,
                                           const std::filesystem::path& baseDir,
                                           const std::vector<std::string>& overrides = {},
                                           uint64_t maxMemory = 0);

// A scene given as JSON text (a Python dict, serialised): parsed and checked once
// (parseJsonText), then as loadSceneJson.
std::unique_ptr<RenderScene> loadSceneText(const std::string& text, const std::string& name,
                                           const std::filesystem::path& baseDir,
                                           const std::vector<std::string>& overrides, uint64_t maxMemory,
                                           JsonLines lines);

void applyOverride(nlohmann::ordered_json& json, const std::string& assignment);

}  // namespace lancer
