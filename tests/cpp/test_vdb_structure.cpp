// The walk over an OpenVDB file's structure before OpenVDB reads it
// (plugins/volumes/vdb_structure.h).
//
//   - VdbStructure.RealFilesPass: scenes/data/cloud.vdb (one grid) and plume.vdb (two:
//     the walk reaches the second descriptor through the first grid's end position) and,
//     when $LANCER_ASSETS holds it, the Houdini-written smoke1.vdb (file version 223, with
//     file metadata) have no problem, and the walk names their grids.
//   - VdbStructure.LengthsPastTheEnd: one length or count of cloud.vdb made 2^31 - 1 (the
//     kind fuzz_vdb found) is refused with the place and the sizes, and the reader gives
//     that as its one line before OpenVDB allocates; control: the intact file reads.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "core/error.h"
#include "core/geometry/mesh_data.h"
#include "plugins/volumes/vdb_file.h"
#include "plugins/volumes/vdb_structure.h"

using namespace lancer;

namespace {

std::string bytesOf(const std::string& path) {
  return readFileBytes(path, path);
}

std::string withU32(std::string bytes, size_t at, uint32_t value) {
  std::memcpy(&bytes[at], &value, 4);
  return bytes;
}

const std::string kData = std::string(LANCER_SOURCE_DIR) + "/scenes/data/";

}  // namespace

TEST_CASE("VdbStructure.RealFilesPass") {
  std::vector<std::string> names;
  CHECK(vdbStructureProblem(bytesOf(kData + "cloud.vdb"), &names) == "");
  CHECK(names == std::vector<std::string>{"density"});
  names.clear();
  CHECK(vdbStructureProblem(bytesOf(kData + "plume.vdb"), &names) == "");
  CHECK(names == std::vector<std::string>{"density", "temperature"});
  // The walk followed every float grid's data to the end its descriptor gives.
  for (const char* file : {"cloud.vdb", "plume.vdb"})
    for (const VdbLayout::Grid& grid : walkVdbStructure(bytesOf(kData + file)).grids) CHECK(grid.walked);
  const char* assets = std::getenv("LANCER_ASSETS");
  std::string smoke =
      std::string(assets ? assets : LANCER_SOURCE_DIR "/../shared/assets") + "/volumes/smoke1.vdb";
  if (!std::filesystem::exists(smoke)) {
    WARN("the assets' volumes/smoke1.vdb is absent (" << smoke << "): its case is not run");
    return;
  }
  names.clear();
  CHECK(vdbStructureProblem(bytesOf(smoke), &names) == "");
  CHECK(names == std::vector<std::string>{"density"});
  CHECK(walkVdbStructure(bytesOf(smoke)).grids.at(0).walked);
}

TEST_CASE("VdbStructure.LengthsPastTheEnd") {
  const std::string cloud = bytesOf(kData + "cloud.vdb");
  REQUIRE(cloud.size() == 111911);
  const uint32_t huge = 0x7fffffff;
  // cloud.vdb: the header ends at 0x39 (file version 224, grid offsets, UUID); the file's
  // metadata count is there (0 entries), the grid count at 0x3d, the descriptor from 0x41
  // (its name's length first), the grid at 0x86: compression flags, then its metadata's
  // count at 0x8a (9 entries) and the first entry's name length at 0x8e ("class").
  CHECK(vdbStructureProblem(withU32(cloud, 0x8e, huge)) ==
        "grid 'density''s metadata: a name of 2147483647 bytes where 111765 remain");
  CHECK(vdbStructureProblem(withU32(cloud, 0x8a, huge)) ==
        "grid 'density''s metadata: 2147483647 entries where 111769 bytes remain");
  CHECK(vdbStructureProblem(withU32(cloud, 0x39, huge)) ==
        "the file's metadata: 2147483647 entries where 111850 bytes remain");
  CHECK(vdbStructureProblem(withU32(cloud, 0x3d, huge)) == "2147483647 grids where 111846 bytes remain");
  CHECK(vdbStructureProblem(withU32(cloud, 0x41, huge)) ==
        "grid 1's descriptor: its name of 2147483647 bytes where 111842 remain");
  // The reader says it in one line, before OpenVDB reads (and allocates) anything.
  CHECK_THROWS_MATCHES(
      readVdbGrids(withU32(cloud, 0x8e, huge), "cloud.vdb", {{"density", "density_grid"}}), Error,
      Catch::Matchers::Message("cloud.vdb: the OpenVDB file is truncated or corrupt: grid "
                               "'density''s metadata: a name of 2147483647 bytes where 111765 "
                               "remain"));
  // Control: the intact file reads.
  CHECK(readVdbGrids(cloud, "cloud.vdb", {{"density", "density_grid"}}).size() == 1);
  // A file cut inside the header.
  CHECK(vdbStructureProblem(cloud.substr(0, 20)) == "the header: the file ends inside it");
}
