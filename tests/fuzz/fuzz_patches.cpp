// The Newell patch-file reader of the patches plugin (plugins/patches/patch_file.cpp) on
// the text of a file: Bezier patches with finite control points, or one line of error.
//
// fuzz-seeds: scenes/data/*.patches
// fuzz-sources: plugins/patches/patch_file.cpp core/error.cpp
// fuzz-link: none
#include <cmath>
#include <cstdint>
#include <string>

#include "plugins/patches/patch_file.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  lancer::fuzz::expectCleanResult([&] {
    for (const lancer::bezier::Patch& patch : lancer::parsePatchText(text, "fuzz.patches"))
      for (const auto& p : patch)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
          lancer::fuzz::bug("a non-finite control point");
  });
  return 0;
}
