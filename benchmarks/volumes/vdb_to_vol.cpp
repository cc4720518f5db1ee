// lancer_vdb_to_vol: an OpenVDB float grid as a dense Mitsuba 3 grid volume (.vol), for the
// peer benchmark (benchmarks/volumes/README.md). OpenVDB stays on lancer's side: Python
// gets the .vol file and one JSON line about it.
//
//   lancer_vdb_to_vol IN.vdb OUT.vol [--grid density]
//
// What Mitsuba's gridvolume does with the file (src/volumes/grid.cpp, Dr.Jit's Texture3f,
// trilinear filter, wrap mode clamp): the N voxels along an axis span the unit cube of the
// volume's to_world, voxel i centred at (i + 0.5) / N; lookups at p compute p N - 0.5 and
// interpolate the two nearest voxels, clamping at the edges.
//
// What lancer's vdb medium does (plugins/volumes/grid_medium.h): trilinear interpolation in
// index space (OpenVDB's BoxSampler, voxel (i, j, k) centred at the integer point), the
// medium empty outside the active voxels' bounding box dilated by one voxel.
//
// So the file holds the voxels of the active box dilated by one voxel on every side (the
// dilation voxels are background 0, so Mitsuba's clamped border reads 0 and the function
// is the same everywhere), and its box runs from index (min - 1.5) to (max + 1.5): each
// voxel's Mitsuba centre is then exactly its OpenVDB index point. The box is written in
// the grid's world space (its index-to-world map, which must be a scale and translation);
// a lancer "transform" on the medium goes into Mitsuba's to_world on top.
//
// Printed: {"dims": [nx, ny, nz], "index_min", "index_max" (the active box, inclusive),
// "world_min", "world_max" (the .vol's box), "voxel", "max", "negative_voxels",
// "active_voxels"}. Voxel values are written as they are (not clamped): lancer clamps
// the interpolated density at 0, Mitsuba does not, so the tool counts negative voxels.
#include <openvdb/openvdb.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/geometry/mesh_data.h"  // readFileBytes
#include "plugins/volumes/vdb_file.h"

int main(int argc, char** argv) {
  std::string in, out, gridName = "density";
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--grid" && i + 1 < argc)
      gridName = argv[++i];
    else if (in.empty())
      in = a;
    else if (out.empty())
      out = a;
    else
      in.clear(), i = argc;
  }
  if (in.empty() || out.empty()) {
    std::fprintf(stderr, "usage: %s IN.vdb OUT.vol [--grid density]\n", argv[0]);
    return 2;
  }
  try {
    lancer::initializeOpenVdb();
    auto grids = lancer::readVdbGrids(lancer::readFileBytes(in, in), in, {{gridName, "--grid"}});
    const openvdb::FloatGrid& grid = *grids[0];
    std::string problem = lancer::checkRenderableGrid(grid);
    if (!problem.empty()) throw lancer::Error(in + ": " + problem);
    openvdb::Mat4d m = grid.transform().baseMap()->getAffineMap()->getMat4();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        if (r != c && m(r, c) != 0)
          throw lancer::Error(in +
                              ": the grid's index-to-world map rotates or shears; only scale and "
                              "translation are converted");
    openvdb::CoordBBox box = grid.evalActiveVoxelBoundingBox();
    if (box.empty()) throw lancer::Error(in + ": the grid has no active voxels");
    const openvdb::Coord lo = box.min().offsetBy(-1), hi = box.max().offsetBy(1);
    const openvdb::Coord n = hi - lo + openvdb::Coord(1);
    std::vector<float> values(size_t(n.x()) * n.y() * n.z());
    auto accessor = grid.getConstAccessor();
    float maxValue = 0;
    uint64_t negative = 0;
    size_t at = 0;
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          float v = accessor.getValue(openvdb::Coord(x, y, z));
          maxValue = std::max(maxValue, v);
          negative += v < 0;
          values[at++] = v;
        }
    openvdb::Vec3d wmin = grid.indexToWorld(openvdb::Vec3d(lo.x() - 0.5, lo.y() - 0.5, lo.z() - 0.5));
    openvdb::Vec3d wmax = grid.indexToWorld(openvdb::Vec3d(hi.x() + 0.5, hi.y() + 0.5, hi.z() + 0.5));
    std::ofstream f(out, std::ios::binary);
    auto put32 = [&](int32_t v) { f.write(reinterpret_cast<const char*>(&v), 4); };
    auto putf = [&](float v) { f.write(reinterpret_cast<const char*>(&v), 4); };
    f.write("VOL", 3);
    f.put(char(3));
    put32(1);  // float32
    put32(n.x()), put32(n.y()), put32(n.z());
    put32(1);  // channels
    for (int k = 0; k < 3; ++k) putf(float(std::min(wmin[k], wmax[k])));
    for (int k = 0; k < 3; ++k) putf(float(std::max(wmin[k], wmax[k])));
    f.write(reinterpret_cast<const char*>(values.data()), std::streamsize(values.size() * sizeof(float)));
    f.close();
    if (!f) throw lancer::Error(out + ": could not write the file");
    std::printf(
        "{\"dims\": [%d, %d, %d], \"index_min\": [%d, %d, %d], \"index_max\": [%d, %d, %d], "
        "\"world_min\": [%.9g, %.9g, %.9g], \"world_max\": [%.9g, %.9g, %.9g], \"voxel\": %.9g, \"max\": "
        "%.9g, "
        "\"negative_voxels\": %llu, \"active_voxels\": %llu}\n",
        n.x(), n.y(), n.z(), box.min().x(), box.min().y(), box.min().z(), box.max().x(), box.max().y(),
        box.max().z(), std::min(wmin[0], wmax[0]), std::min(wmin[1], wmax[1]), std::min(wmin[2], wmax[2]),
        std::max(wmin[0], wmax[0]), std::max(wmin[1], wmax[1]), std::max(wmin[2], wmax[2]),
        grid.voxelSize()[0], maxValue, (unsigned long long)negative,
        (unsigned long long)grid.activeVoxelCount());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
