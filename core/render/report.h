// The render report: for each effect whether it ran and why, the plugins loaded,
// time per phase, rays by kind, NaN/Inf samples caught and peak memory. Written as
// JSON next to every image; `lancer info` prints the scene part without rendering.
#pragma once
#include <nlohmann/json.hpp>

#include "core/render/renderer.h"
#include "core/scene/scene.h"

namespace lancer {

// What is known before rendering: settings, effects, plugins, notes, load phases.
nlohmann::ordered_json sceneReport(const Scene& scene);
// The scene report plus the render's figures.
nlohmann::ordered_json renderReport(const Scene& scene, const RenderResult& result);
// Peak resident memory of this process, in bytes.
size_t peakMemoryBytes();
// Writes JSON to path atomically (temporary, then rename).
void writeJsonFile(const nlohmann::ordered_json& json, const std::string& path);

}  // namespace lancer
