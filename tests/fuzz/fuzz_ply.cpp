// The PLY reader (core/geometry/ply_reader.cpp), ASCII and both binary byte orders, on the
// bytes of a file: a MeshData that keeps mesh_data.h's promises, or one line of error.
//
// fuzz-seeds: tests/data/*.ply tests/broken_scenes/meshes/*.ply
// fuzz-sources: core/geometry/obj_reader.cpp core/geometry/ply_reader.cpp core/geometry/mesh_io.cpp core/error.cpp
// fuzz-link: none
#include <cstdint>
#include <string_view>

#include "core/geometry/mesh_readers.h"
#include "tests/fuzz/mesh_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  lancer::fuzz::expectCleanResult(
      [&] { lancer::fuzz::checkMesh(lancer::meshio::readPly(bytes, "fuzz.ply")); });
  return 0;
}
