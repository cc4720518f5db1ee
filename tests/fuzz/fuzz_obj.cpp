// The OBJ reader (core/geometry/obj_reader.cpp) on the bytes of a file: a MeshData that
// keeps mesh_data.h's promises, or one line "fuzz.obj:LINE: message".
//
// fuzz-seeds: scenes/data/*.obj tests/data/*.obj tests/broken_scenes/meshes/*.obj
// fuzz-sources: core/geometry/obj_reader.cpp core/geometry/ply_reader.cpp core/geometry/mesh_io.cpp core/error.cpp
// fuzz-link: none
// fuzz-options: -max_len=16384
#include <cstdint>
#include <string_view>

#include "core/geometry/mesh_readers.h"
#include "tests/fuzz/mesh_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  lancer::fuzz::expectCleanResult(
      [&] { lancer::fuzz::checkMesh(lancer::meshio::readObj(text, "fuzz.obj")); });
  return 0;
}
