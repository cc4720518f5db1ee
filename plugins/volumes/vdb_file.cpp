#include "plugins/volumes/vdb_file.h"

#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/io/Stream.h>

#include <cmath>
#include <cstring>
#include <istream>
#include <memory>
#include <mutex>
#include <streambuf>

#include "core/error.h"
#include "plugins/volumes/vdb_structure.h"

namespace lancer {

namespace {

// The file's bytes as a stream that reads on past their end as zeros (up to a cap, then
// end of file) and remembers that it did. OpenVDB 10's reader does not check every read:
// on a truncated file it goes on with the bytes its buffers happened to hold (valgrind:
// "conditional jump depends on uninitialised value" in its metadata and blosc readers),
// so the same file gave different messages from run to run. With zeros it reads the same
// thing every time, and a read past the end is reported as truncation, whatever OpenVDB
// made of the zeros.
class PaddedBuffer final : public std::streambuf {
 public:
  explicit PaddedBuffer(const std::string& bytes) : bytes_(bytes) {
    char* begin = const_cast<char*>(bytes_.data());
    setg(begin, begin, begin + bytes_.size());
  }
  bool overran() const { return padded_ > 0; }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    if (padded_ >= kPaddingCap) return traits_type::eof();
    padded_ += sizeof zeros_;
    setg(zeros_, zeros_, zeros_ + sizeof zeros_);
    return 0;
  }
  pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override {
    // Only where the reader stands (tellg) and seeks within the file proper.
    if (padded_ > 0) return pos_type(off_type(-1));
    off_type base = dir == std::ios_base::beg   ? 0
                    : dir == std::ios_base::cur ? gptr() - eback()
                                                : off_type(bytes_.size());
    return seekpos(pos_type(base + off), std::ios_base::in);
  }
  pos_type seekpos(pos_type pos, std::ios_base::openmode) override {
    if (padded_ > 0 || pos < 0 || size_t(pos) > bytes_.size()) return pos_type(off_type(-1));
    char* begin = const_cast<char*>(bytes_.data());
    setg(begin, begin + off_type(pos), begin + bytes_.size());
    return pos;
  }

 private:
  static constexpr uint64_t kPaddingCap = uint64_t(64) << 20;
  const std::string& bytes_;
  char zeros_[65536] = {};
  uint64_t padded_ = 0;
};

}  // namespace

void initializeOpenVdb() {
  static std::once_flag once;
  std::call_once(once, [] {
    openvdb::initialize();
    // The delayed-load table a file written by io::File carries ("file_delayed_load") is
    // read by its own counts, which no walk of vdb_structure.h checks; lancer reads whole
    // streams (no delayed loading), so it is kept as unknown metadata: its stated bytes.
    openvdb::io::DelayedLoadMetadata::unregisterType();
  });
}

std::string checkGridTransform(const openvdb::FloatGrid& grid) {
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
  return "";
}

std::string checkRenderableGrid(const openvdb::FloatGrid& grid) {
  std::string problem = checkGridTransform(grid);
  if (!problem.empty()) return problem;
  // Inactive values too: OpenVDB's samplers read them.
  for (auto it = grid.cbeginValueAll(); it; ++it)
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
  // Before OpenVDB allocates the lengths the file states (vdb_structure.h).
  const VdbLayout layout = walkVdbStructure(bytes);
  if (!layout.problem.empty())
    throw Error(displayName + ": the OpenVDB file is truncated or corrupt: " + layout.problem);

  // OpenVDB reads the bytes of a one-grid file, padded past its end so that a short read is
  // seen as truncation.
  auto readGrids = [&](const std::string& file) {
    openvdb::GridPtrVecPtr grids;
    auto buffer = std::make_unique<PaddedBuffer>(file);
    try {
      std::istream stream(buffer.get());
      openvdb::io::Stream reader(stream, /*delayLoad=*/false);
      grids = reader.getGrids();
    } catch (const std::exception& e) {
      if (buffer->overran()) throw Error(displayName + ": the OpenVDB file is truncated");
      // OpenVDB's messages carry no file name, and may span lines (Error makes them one).
      throw Error(displayName + ": cannot read the OpenVDB file (" + e.what() + ")");
    }
    if (buffer->overran()) throw Error(displayName + ": the OpenVDB file is truncated");
    if (!grids) throw Error(displayName + ": cannot read the OpenVDB file (no grids)");
    return grids;
  };
  // Only the float grids asked for are read, each on its own, cut out of the file where the
  // walk found it (vdbGridFile): OpenVDB never reads a grid the walk did not follow to its end.
  std::string names;
  for (const VdbLayout::Grid& grid : layout.grids)
    names += (names.empty() ? "" : ", ") + quotedToken(grid.name);
  std::vector<openvdb::FloatGrid::Ptr> out;
  for (const VdbGridRequest& request : requests) {
    const std::string where = displayName + ": ", name = quotedToken(request.name);
    const VdbLayout::Grid* grid = nullptr;
    for (const VdbLayout::Grid& g : layout.grids)
      if (!grid && g.name == request.name) grid = &g;
    if (!grid)
      throw VdbGridError(where + "no grid " + name +
                             " (the file has: " + (names.empty() ? "no grids" : names) +
                             (layout.unknownAfter.empty()
                                  ? ""
                                  : "; in this stream without grid offsets, those after " +
                                        quotedToken(layout.unknownAfter) + " are unknown to lancer") +
                             ")",
                         request.key);
    if (!grid->instanceParent.empty())
      throw VdbGridError(where + "grid " + name + " is an instance of grid " +
                             quotedToken(grid->instanceParent) + ", which lancer does not read",
                         request.key);
    if (grid->valueType() != "float")
      throw VdbGridError(
          where + "grid " + name + " is of type " + quotedToken(grid->valueType()) + ", expected float",
          request.key);
    if (!grid->walked)
      throw VdbGridError(where + "grid " + name + " has the tree type " + quotedToken(grid->type) +
                             ", which lancer does not read (OpenVDB's standard float tree, 5-4-3)",
                         request.key);
    openvdb::GridPtrVecPtr read = readGrids(vdbGridFile(bytes, *grid, layout.indexed));
    openvdb::FloatGrid::Ptr floatGrid =
        read->size() == 1 ? openvdb::gridPtrCast<openvdb::FloatGrid>((*read)[0]) : nullptr;
    if (!floatGrid)
      throw VdbGridError(where + "grid " + name + ": OpenVDB did not read it as a float grid", request.key);
    std::string problem = checkRenderableGrid(*floatGrid);
    if (!problem.empty()) throw VdbGridError(where + "grid " + name + ": " + problem, request.key);
    out.push_back(floatGrid);
  }
  return out;
}

}  // namespace lancer
