// The volumes plugin's OpenVDB reading (plugins/volumes/vdb_file.cpp) on the bytes of a
// file, then the grid medium built from what it read (its majorant grid) and rays through
// it. A file gives grids that keep the reader's promises (float grids, cubic voxels,
// finite values) and a medium whose transmittances are finite and in [0, 1], or one line
// of error.
//
// fuzz-seeds: scenes/data/*.vdb tests/broken_scenes/volumes/*.vdb
// fuzz-libraries: lancer_volumes
// fuzz-options: -max_len=1048576
#include <cmath>
#include <cstdint>
#include <string>

#include "core/media/tracking.h"
#include "core/params/params.h"
#include "core/plugin/build_context.h"
#include "plugins/volumes/grid_medium.h"
#include "plugins/volumes/vdb_file.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  lancer::fuzz::expectCleanResult([&] {
    using namespace lancer;
    auto grids = readVdbGrids(bytes, "fuzz.vdb", {{"density", "density_grid"}});
    if (grids.size() != 1 || !grids[0]) fuzz::bug("no grid and no error");
    if (!checkRenderableGrid(*grids[0]).empty()) fuzz::bug("a grid the reader should have refused");
    // A small memory limit: a file that declares a huge grid must be refused by the budget.
    Json keys{{"sigma_s", 1.0}, {"majorant_cell", 4}};
    Params params(keys, "fuzz.json", "media.m");
    BuildContext context("fuzz.json", ".", uint64_t(1) << 28);
    VolumeGrids volume;
    volume.density = grids[0];
    volume.source = "fuzz";
    auto medium = makeGridMedium(volume, readGridMediumOptions(params), params, context);
    openvdb::CoordBBox box = grids[0]->evalActiveVoxelBoundingBox();
    openvdb::Vec3d centre = grids[0]->indexToWorld(box.getCenter());
    Vec3f target(float(centre.x()), float(centre.y()), float(centre.z()));
    for (int i = 0; i < 8; ++i) {
      Vec3f dir = normalize(Vec3f(float(i & 1) - 0.3f, float((i >> 1) & 1) - 0.6f, float(i >> 2) - 0.45f));
      SampleStream samples(1, uint64_t(i), 0);
      Color t = transmittance(*medium, target - dir * 1e3f, dir, 2e3f, samples);
      for (float c : {t.x, t.y, t.z})
        if (!(c >= 0 && c <= 1)) fuzz::bug("a transmittance outside [0, 1]");
    }
  });
  return 0;
}
