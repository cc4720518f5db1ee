// The strand readers of the hair plugin (plugins/hair/strand_files.cpp) on the bytes of a
// file: `.hair` when they begin with "HAIR", else `.strands`. Strands that keep the
// reader's promises (every strand of 2 points or more, the counts adding up to the points,
// per-point arrays of the right length, finite points, radii >= 0), or one line of error.
//
// fuzz-seeds: @build/test-data/hair/*.hair @build/test-data/hair/*.strands @build/test-data/hair/broken/*.hair
// fuzz-sources: plugins/hair/strand_files.cpp core/geometry/obj_reader.cpp core/geometry/ply_reader.cpp core/geometry/mesh_io.cpp core/error.cpp
// fuzz-link: none
#include <cmath>
#include <cstdint>
#include <string_view>

#include "plugins/hair/strand_files.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  lancer::fuzz::expectCleanResult([&] {
    using lancer::fuzz::bug;
    bool hair = bytes.substr(0, 4) == "HAIR";
    lancer::hair::Strands s = hair ? lancer::hair::readHairFile(bytes, "fuzz.hair")
                                   : lancer::hair::readStrandsFile(bytes, "fuzz.strands");
    uint64_t total = 0;
    for (uint32_t count : s.counts) {
      if (count < 2) bug("a strand of fewer than 2 points");
      total += count;
    }
    if (s.counts.empty()) bug("no strands");
    if (total != s.points.size()) bug("the counts do not add up to the points");
    for (size_t n : {s.radii.size(), s.colors.size(), s.transparency.size()})
      if (n != 0 && n != s.points.size()) bug("a per-point array of the wrong length");
    for (const auto& p : s.points)
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) bug("a non-finite point");
    for (float r : s.radii)
      if (!(r >= 0) || !std::isfinite(r)) bug("a negative or non-finite radius");
  });
  return 0;
}
