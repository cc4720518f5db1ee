// The scene loader: JSON bytes through parsing, type resolution (the plugins load as the
// command line loads them), the build of every part and the Embree commit, to a
// RenderScene, as `lancer info` does. Nothing is rendered: the loader allocates nothing per
// pixel, so the film's size needs no cap, and no pass runs.
//
// Relative file names resolve in a folder of links to the files the seeds name
// (scenes/data/, tests/broken_scenes/meshes/ and textures/), so that mutations of the
// seeds reach the mesh, patch and image readers through the loader too. Converted textures
// and pass results go to the scratch folder.
//
// fuzz-seeds: scenes/*.json tests/broken_scenes/*.json
// fuzz-options: -max_len=16384
#include <cstdint>
#include <string>

#include "core/loader/scene_loader.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

std::filesystem::path g_base;

void link(const std::filesystem::path& target, const char* name) {
  std::filesystem::create_directory_symlink(target, g_base / name);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  using lancer::fuzz::sourceDir;
  lancer::fuzz::useScratchCaches();
  g_base = lancer::fuzz::scratchDir() / "scene";
  std::filesystem::create_directories(g_base);
  link(sourceDir() / "scenes/data", "data");
  link(sourceDir() / "tests/broken_scenes/meshes", "meshes");
  link(sourceDir() / "tests/broken_scenes/textures", "textures");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  lancer::fuzz::expectCleanResult([&] {
    auto json = lancer::parseJsonText(text, "fuzz.json");
    lancer::loadSceneJson(std::move(json), "fuzz.json", g_base);
  });
  return 0;
}
