#include "plugins/volumes/vdb_file.h"

#include <openvdb/io/Stream.h>

#include <cmath>
#include <cstring>
#include <mutex>
#include <sstream>

#include "core/error.h"

namespace lancer {

void initializeOpenVdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

std::string checkRenderableGrid(const openvdb::FloatGrid& grid) {
  const openvdb::math::Transform& transform = grid.transform();
  if (!transform.isLinear()) return "its transform is not linear (" + transform.mapType() + ")";
  openvdb::Vec3d size = transform.voxelSize();
  if (!grid.hasUniformVoxels()) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "voxels are not cubic (%g x %g x %g); lancer renders uniform voxels only",
                  size.x(), size.y(), size.z());
    return buf;
  }
  if (!(size.x() > 0) || !std::isfinite(size.x())) return "its voxel size is not a positive finite number";
  for (auto it = grid.cbeginValueOn(); it; ++it)
    if (!std::isfinite(*it)) {
      openvdb::Coord c = it.getCoord();
      return "non-finite value at voxel (" + std::to_string(c.x()) + ", " + std::to_string(c.y()) + ", " +
             std::to_string(c.z()) + ")";
    }
  if (!std::isfinite(grid.background())) return "its background value is not finite";
  return "";
}

std::vector<openvdb::FloatGrid::Ptr> readVdbGrids(const std::string& bytes, const std::string& displayName,
                                                  const std::vector<VdbGridRequest>& requests) {
  initializeOpenVdb();
  // OpenVDB's files begin with the 64-bit magic number 0x56444220 ("VDB " read as an int).
  constexpr int64_t kMagic = 0x56444220;
  int64_t magic = 0;
  if (bytes.size() >= sizeof magic) std::memcpy(&magic, bytes.data(), sizeof magic);
  if (magic != kMagic) throw Error(displayName + ": not an OpenVDB file (no 'VDB' magic number)");

  openvdb::GridPtrVecPtr grids;
  try {
    std::istringstream stream(bytes, std::ios_base::binary);
    openvdb::io::Stream reader(stream, /*delayLoad=*/false);
    grids = reader.getGrids();
  } catch (const std::exception& e) {
    // OpenVDB's messages carry no file name, and may span lines.
    std::string message = e.what();
    for (char& c : message)
      if (c == '\n' || c == '\r') c = ' ';
    throw Error(displayName + ": cannot read the OpenVDB file (" + message + ")");
  }
  std::vector<openvdb::FloatGrid::Ptr> out;
  for (const VdbGridRequest& request : requests) {
    openvdb::GridBase::Ptr found;
    std::string names;
    for (const auto& grid : *grids) {
      names += (names.empty() ? "" : ", ") + grid->getName();
      if (!found && grid->getName() == request.name) found = grid;
    }
    std::string where = displayName + ": " + request.key + ": ";
    if (!found)
      throw Error(where + "no grid '" + request.name +
                  "' (the file has: " + (names.empty() ? "no grids" : names) + ")");
    auto floatGrid = openvdb::gridPtrCast<openvdb::FloatGrid>(found);
    if (!floatGrid)
      throw Error(where + "grid '" + request.name + "' is of type " + found->valueType() +
                  ", expected float");
    std::string problem = checkRenderableGrid(*floatGrid);
    if (!problem.empty()) throw Error(where + "grid '" + request.name + "': " + problem);
    out.push_back(floatGrid);
  }
  return out;
}

}  // namespace lancer
