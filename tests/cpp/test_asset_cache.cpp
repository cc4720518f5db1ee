// The process-wide asset cache (core/plugin/asset_cache.h): an unchanged file is read once.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/loader/scene_loader.h"
#include "core/plugin/asset_cache.h"
#include "test_helpers.h"

using namespace lancer;
namespace fs = std::filesystem;

namespace {

fs::path scratch() {
  fs::path dir = fs::path(LANCER_BINARY_DIR) / ("test-assets-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

void writeTriangle(const fs::path& file, double x) {
  std::ofstream(file) << "v 0 0 0\nv " << x << " 0 0\nv 0 1 0\nf 1 2 3\n";
}

uint64_t meshLoads() {
  return AssetCache::global().counts()["mesh"].loads;
}

}  // namespace

TEST_CASE("AssetCache.ReadsAnUnchangedFileOnce", "[assets]") {
  fs::path dir = scratch();
  writeTriangle(dir / "tri.obj", 1);
  Json scene = Json::parse(R"({"film": {"width": 8, "height": 8},
      "objects": [{"type": "mesh", "file": "tri.obj"}, {"type": "mesh", "file": "tri.obj",
                   "transform": [{"translate": [0, 0, -1]}]}]})");
  const uint64_t before = meshLoads();
  auto first = loadSceneJson(scene, "a.json", dir);
  // Two objects name the file: it is parsed once, the second object reuses it.
  CHECK(meshLoads() == before + 1);
  REQUIRE(first->assets.size() == 2);
  CHECK_FALSE(first->assets[0].reused);
  CHECK(first->assets[1].reused);
  first.reset();  // the next frame's scene, after this one is gone: still no read
  for (int frame = 1; frame <= 3; ++frame) {
    auto next = loadSceneJson(scene, "a.json", dir, {"frame=" + std::to_string(frame)});
    CHECK(next->assets[0].reused);
  }
  CHECK(meshLoads() == before + 1);

  // The control: an edited file (another size) is read again, and so is a missing entry
  // after clear().
  writeTriangle(dir / "tri.obj", 12.5);
  auto edited = loadSceneJson(scene, "a.json", dir);
  CHECK(meshLoads() == before + 2);
  CHECK_FALSE(edited->assets[0].reused);
  AssetCache::global().clear();
  loadSceneJson(scene, "a.json", dir);
  CHECK(meshLoads() == before + 3);
  fs::remove_all(dir);
}

TEST_CASE("AssetCache.KeepsWhatFitsItsLimit", "[assets]") {
  fs::path dir = scratch();
  writeTriangle(dir / "tri.obj", 1);
  Json scene = Json::parse(R"({"objects": [{"type": "mesh", "file": "tri.obj"}]})");
  AssetCache& cache = AssetCache::global();
  const uint64_t limit = cache.limitBytes();
  // A limit below the mesh's 48 bytes (3 positions, 3 indices): it is not kept.
  cache.setLimitBytes(40);
  const uint64_t before = meshLoads();
  loadSceneJson(scene, "a.json", dir);
  loadSceneJson(scene, "a.json", dir);
  CHECK(meshLoads() == before + 2);
  // The control: at 48 bytes it is.
  cache.setLimitBytes(48);
  loadSceneJson(scene, "a.json", dir);
  CHECK(loadSceneJson(scene, "a.json", dir)->assets[0].reused);
  CHECK(meshLoads() == before + 3);
  // Lowering the limit evicts it.
  cache.setLimitBytes(47);
  CHECK_FALSE(loadSceneJson(scene, "a.json", dir)->assets[0].reused);
  cache.setLimitBytes(limit);
  fs::remove_all(dir);
}

TEST_CASE("AssetCache.ErrorsAreNotKept", "[assets]") {
  fs::path dir = scratch();
  std::ofstream(dir / "bad.obj") << "v 0 0 0\nf 1 2 3\n";
  Json scene = Json::parse(R"({"objects": [{"type": "mesh", "file": "bad.obj"}]})");
  const uint64_t before = meshLoads();
  for (int i = 0; i < 2; ++i)
    CHECK_THROWS_WITH(loadSceneJson(scene, "a.json", dir),
                      Catch::StartsWith("a.json: objects[0].file: bad.obj:2: "));
  CHECK(meshLoads() == before + 2);  // each attempt read the file again
  fs::remove_all(dir);
}
