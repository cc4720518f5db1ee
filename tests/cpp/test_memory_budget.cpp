// The memory budget (core/plugin/memory_budget.h): sizes as the command line and Python
// give them, the one-line refusal at the JSON path, and reservations that add up.
#include <catch2/catch.hpp>

#include "core/error.h"
#include "core/loader/scene_loader.h"
#include "core/params/params.h"
#include "core/plugin/memory_budget.h"

using namespace lancer;

TEST_CASE("MemoryBudget.ParsesSizes") {
  REQUIRE(parseMemorySize("1000") == 1000);
  REQUIRE(parseMemorySize("64K") == 64 * 1024);
  REQUIRE(parseMemorySize("512M") == 512ull << 20);
  REQUIRE(parseMemorySize("8G") == 8ull << 30);
  REQUIRE(parseMemorySize("8g") == 8ull << 30);
  REQUIRE(parseMemorySize("8GiB") == 8ull << 30);
  REQUIRE(parseMemorySize("8GB") == 8ull << 30);
  REQUIRE(parseMemorySize("1.5G") == 3ull << 29);
  REQUIRE(parseMemorySize("2T") == 2ull << 40);
  for (const char* bad :
       {"", "G", "abc", "8X", "-1G", "0", "0.1", "1..5G", "8 G", "8GiBs", "1e3", "99999999T"})
    REQUIRE_THROWS_WITH(parseMemorySize(bad),
                        std::string("expected a memory size such as 512M, 8G or 1T, got '") + bad + "'");
}

TEST_CASE("MemoryBudget.FormatsAndSaturates") {
  REQUIRE(formatBytes(512) == "512 bytes");
  REQUIRE(formatBytes(64 * 1024) == "64.0 KiB");
  REQUIRE(formatBytes(3ull << 29) == "1.5 GiB");
  REQUIRE(saturatingMul(uint64_t(1) << 40, uint64_t(1) << 40) == UINT64_MAX);
  REQUIRE(saturatingMul(3, 4) == 12);
  REQUIRE(saturatingAdd(UINT64_MAX - 1, 5) == UINT64_MAX);
  REQUIRE(triangleMeshBytes(UINT64_MAX, 2) == UINT64_MAX);
}

TEST_CASE("MemoryBudget.DefaultIsEightyPercentOfMemTotal") {
  uint64_t limit = defaultMemoryLimit();
  REQUIRE(limit > 0);
  REQUIRE(limit < UINT64_MAX);  // /proc/meminfo is readable on the machines we test on
  REQUIRE(MemoryBudget().limit() == limit);
  REQUIRE(MemoryBudget(1234).limit() == 1234);
}

TEST_CASE("MemoryBudget.ReservationsAddUpAndFailAtThePath") {
  Json object = Json::object({{"level", 8}});
  Params params(object, "s.json", "objects[2]");
  MemoryBudget budget(100 << 20);
  budget.reserve(60 << 20, "the film", params, "");
  REQUIRE(budget.reserved() == 60 << 20);
  REQUIRE_THROWS_WITH(
      budget.reserve(50 << 20, "subdivision level 8", params, "level"),
      "s.json: objects[2].level: subdivision level 8 would need 50.0 MiB, more than the 40.0 MiB "
      "left of the memory limit of 100.0 MiB");
  REQUIRE(budget.reserved() == 60 << 20);            // a refusal reserves nothing
  budget.reserve(40 << 20, "the rest", params, "");  // control: exactly what is left fits
  REQUIRE_THROWS_WITH(
      budget.reserve(1, "one byte", params, ""),
      "s.json: objects[2]: one byte would need 1 byte, more than the memory limit of 100.0 MiB");
  MemoryBudget empty(1 << 20);
  REQUIRE_THROWS_WITH(
      empty.reserve(UINT64_MAX, "everything", params, "level"),
      "s.json: objects[2].level: everything would need 16.0 EiB, more than the memory limit of 1.0 MiB");
}

TEST_CASE("MemoryBudget.TheLoaderReservesTheFilm") {
  auto json = parseJsonText(R"({"film": {"width": 1000, "height": 1000, "aovs": []}})", "f.json");
  // 10^6 pixels x (44 bytes of sums + 2 x 4 float channels) = 76 MB.
  REQUIRE_THROWS_WITH(
      loadSceneJson(json, "f.json", ".", {}, 64 << 20),
      "f.json: film: the film (1000 x 1000, 4 channels) would need 72.5 MiB, more than the memory "
      "limit of 64.0 MiB");
  REQUIRE(loadSceneJson(json, "f.json", ".", {}, 80 << 20)->film.width == 1000);  // control
  auto variance =
      parseJsonText(R"({"film": {"width": 1000, "height": 1000, "aovs": ["variance"]}})", "v.json");
  // The variance AOV: 72 bytes of sums and three more channels.
  REQUIRE_THROWS_WITH(
      loadSceneJson(variance, "v.json", ".", {}, 80 << 20),
      "v.json: film: the film (1000 x 1000, 7 channels) would need 122.1 MiB, more than the memory "
      "limit of 80.0 MiB");
}
