#include "plugins/volumes/vdb_structure.h"

#include <openvdb/io/Compression.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#include "core/error.h"

namespace lancer {
namespace {

// Reads little-endian integers and length-prefixed strings, recording the first problem.
class Walk {
 public:
  explicit Walk(const std::string& bytes) : b_(bytes) {}

  bool ok() const { return problem_.empty(); }
  const std::string& problem() const { return problem_; }
  size_t position() const { return pos_; }
  size_t remaining() const { return b_.size() - pos_; }
  const char* data() const { return b_.data(); }

  template <typename T>
  bool read(T& value, const std::string& what) {
    if (!ok()) return false;
    if (remaining() < sizeof(T)) return fail(what + ": the file ends inside it");
    std::memcpy(&value, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool skip(uint64_t n, const std::string& what) {
    if (!ok()) return false;
    if (n > remaining())
      return fail(what + " of " + std::to_string(n) + " bytes where " + std::to_string(remaining()) +
                  " remain");
    pos_ += size_t(n);
    return true;
  }
  bool string(const std::string& what, std::string* out = nullptr) {
    uint32_t length = 0;
    if (!read(length, what)) return false;
    size_t start = pos_;
    if (!skip(length, what)) return false;
    if (out) out->assign(b_, start, length);
    return true;
  }
  bool seek(int64_t to, const std::string& what) {
    if (!ok()) return false;
    if (to < int64_t(pos_) || uint64_t(to) > b_.size())
      return fail(what + " at byte " + std::to_string(to) + ", outside bytes " + std::to_string(pos_) +
                  " to " + std::to_string(b_.size()));
    pos_ = size_t(to);
    return true;
  }
  bool fail(const std::string& message) {
    if (ok()) problem_ = message;
    return false;
  }

 private:
  const std::string& b_;
  size_t pos_ = 0;
  std::string problem_;
};

// The value size of OpenVDB's fixed-size metadata types. OpenVDB reads such a value by its
// type, whatever size the entry states, so a size that differs shifts every later read:
// a file whose 'file_bbox_max' turned from vec3i into int32 (12 bytes stated, 4 read) made
// OpenVDB take the next 8 bytes as a name's length and fill 2 GB (fuzz_vdb). Other types
// (string, and types OpenVDB does not know) are read by their stated size. 0: not fixed.
uint32_t fixedMetadataSize(const std::string& type) {
  static const std::pair<const char*, uint32_t> kSizes[] = {
      {"bool", 1},   {"half", 2},   {"float", 4},  {"double", 8}, {"int32", 4},  {"int64", 8},
      {"vec2i", 8},  {"vec2s", 8},  {"vec2d", 16}, {"vec3i", 12}, {"vec3s", 12}, {"vec3d", 24},
      {"vec4i", 16}, {"vec4s", 16}, {"vec4d", 32}, {"mat4s", 64}, {"mat4d", 128}};
  for (const auto& [name, size] : kSizes)
    if (type == name) return size;
  return 0;
}

// A metadata table: a count, then (name, type, sized value) entries of 12 bytes at least.
// halfFloat, if given, gets the value of a bool entry 'is_saved_as_half_float' (-1: none).
bool walkMetadata(Walk& w, const std::string& whose, int* halfFloat = nullptr) {
  uint32_t count = 0;
  if (!w.read(count, whose + ": the entry count")) return false;
  if (uint64_t(count) * 12 > w.remaining())
    return w.fail(whose + ": " + std::to_string(count) + " entries where " + std::to_string(w.remaining()) +
                  " bytes remain");
  for (uint32_t i = 0; i < count; ++i) {
    uint32_t size = 0;
    std::string name, type;
    if (!w.string(whose + ": a name", &name) || !w.string(whose + ": a type name", &type) ||
        !w.read(size, whose + ": a value size"))
      return false;
    uint32_t fixed = fixedMetadataSize(type);
    if (fixed && size != fixed)
      return w.fail(whose + ": " + quotedToken(name) + " of type " + type + " states " +
                    std::to_string(size) + " bytes, its type has " + std::to_string(fixed));
    if (halfFloat && name == "is_saved_as_half_float" && type == "bool") {
      char value = 0;
      if (!w.read(value, whose + ": a value")) return false;
      *halfFloat = value != 0;
      continue;
    }
    if (!w.skip(size, whose + ": a value")) return false;
  }
  return true;
}

// ---- a float grid's data: transform, topology, buffers --------------------------------
//
// As OpenVDB 10 reads a grid of the standard float tree (root, internal nodes of 32^3 and
// 16^3, leaves of 8^3), file versions 222 to 224:
//   transform:  string map type, then the map's doubles (a fixed count per linear type);
//   topology:   int32 buffer count; the root: float background, uint32 tile and child
//               counts, tiles of (int32[3], float, bool), children of (int32[3], node);
//               an internal node: child mask, value mask, its values compressed (below),
//               then its children in mask order; a leaf: its value mask;
//   buffers:    per leaf: its value mask and its 512 values compressed.
// Compressed values: int8 mask metadata (io::Compression.h's values); one or two inactive
//   values, full size, and a selection mask, as it says; then, when the grid's flags have
//   the active-mask bit and the metadata is not NO_MASK_AND_ALL_VALS, only the active
//   values. Each value is a float, or a
//   half when the grid is saved as half (none then when there are none). With blosc or zip
//   the bytes are a block: int64 n, then n compressed bytes, or -n raw bytes when n <= 0,
//   which must be the whole (OpenVDB reads -n bytes into the buffer before it compares:
//   fuzz_vdb found the overflow).
using namespace openvdb::io;  // its compression flags and mask metadata values

// A node mask of `bytes` bytes; setBits, if given, gets the count of its bits set.
bool walkMask(Walk& w, size_t bytes, const std::string& what, uint64_t* setBits = nullptr) {
  size_t start = w.position();
  if (!w.skip(bytes, what)) return false;
  if (setBits) {
    *setBits = 0;
    for (size_t i = 0; i < bytes; i += 8) {  // masks are whole 64-bit words
      uint64_t word;
      std::memcpy(&word, w.data() + start + i, 8);
      *setBits += uint64_t(__builtin_popcountll(word));
    }
  }
  return true;
}

bool walkBlock(Walk& w, uint64_t bytes, uint32_t compression, const std::string& what) {
  if (!(compression & (COMPRESS_BLOSC | COMPRESS_ZIP))) return w.skip(bytes, what);
  int64_t n = 0;
  if (!w.read(n, what + ": its block size")) return false;
  if (n > 0) return w.skip(uint64_t(n), what + ": a compressed block");
  if (n == std::numeric_limits<int64_t>::min() || uint64_t(-n) != bytes)
    return w.fail(what + ": an uncompressed block of " +
                  std::to_string(n == std::numeric_limits<int64_t>::min() ? n : -n) + " bytes where " +
                  std::to_string(bytes) + " are expected");
  return w.skip(bytes, what);
}

bool walkValues(Walk& w, uint64_t count, uint64_t activeValues, size_t maskBytes, uint32_t compression,
                bool half, const std::string& what) {
  int8_t metadata = NO_MASK_AND_ALL_VALS;
  if (!w.read(metadata, what + ": its mask metadata")) return false;
  const bool oneInactive = metadata == NO_MASK_AND_ONE_INACTIVE_VAL || metadata == MASK_AND_ONE_INACTIVE_VAL;
  if (oneInactive || metadata == MASK_AND_TWO_INACTIVE_VALS)
    if (!w.skip(oneInactive ? 4 : 8, what + ": its inactive values")) return false;
  if (metadata == MASK_AND_NO_INACTIVE_VALS || metadata == MASK_AND_ONE_INACTIVE_VAL ||
      metadata == MASK_AND_TWO_INACTIVE_VALS)
    if (!walkMask(w, maskBytes, what + ": its selection mask")) return false;
  if ((compression & COMPRESS_ACTIVE_MASK) && metadata != NO_MASK_AND_ALL_VALS) count = activeValues;
  if (half && count == 0) return true;
  return walkBlock(w, count * (half ? 2 : 4), compression, what);
}

// An internal node of 2^(3 log2Dim) entries (5: the root's children, 4: the leaves' parents);
// leaves counts the leaves below it.
bool walkInternal(Walk& w, int log2Dim, uint32_t compression, bool half, uint64_t& leaves,
                  const std::string& what) {
  const uint64_t entries = uint64_t(1) << (3 * log2Dim);
  const size_t maskBytes = size_t(entries / 8);
  uint64_t children = 0, values = 0;
  if (!walkMask(w, maskBytes, what + ": its child mask", &children) ||
      !walkMask(w, maskBytes, what + ": its value mask", &values) ||
      !walkValues(w, entries, values, maskBytes, compression, half, what))
    return false;
  for (uint64_t c = 0; c < children; ++c) {
    if (log2Dim == 4) {  // its children are leaves: their value masks
      if (!walkMask(w, 64, what + ": a leaf's value mask")) return false;
      ++leaves;
    } else if (!walkInternal(w, 4, compression, half, leaves, what)) {
      return false;
    }
  }
  return true;
}

// Linear maps: their doubles (Maps.h's read()). Others are refused: lancer renders linear
// transforms only.
uint64_t linearMapBytes(const std::string& type) {
  if (type == "AffineMap" || type == "UnitaryMap") return 16 * 8;
  if (type == "ScaleMap" || type == "UniformScaleMap") return 5 * 24;
  if (type == "ScaleTranslateMap" || type == "UniformScaleTranslateMap") return 6 * 24;
  if (type == "TranslationMap") return 24;
  return 0;
}

bool walkFloatGridData(Walk& w, uint32_t compression, bool half, size_t blockPos, const std::string& whose) {
  std::string map;
  if (!w.string(whose + ": its transform", &map)) return false;
  uint64_t mapBytes = linearMapBytes(map);
  if (!mapBytes)
    return w.fail(whose + ": a transform of type " + quotedToken(map) +
                  ", which lancer does not read (linear maps)");
  if (!w.skip(mapBytes, whose + ": its transform")) return false;
  int32_t buffers = 0;
  float background = 0;
  uint32_t tiles = 0, children = 0;
  if (!w.read(buffers, whose + ": its topology") || !w.read(background, whose + ": its background") ||
      !w.read(tiles, whose + ": its tile count") || !w.read(children, whose + ": its child count"))
    return false;
  if (uint64_t(tiles) * 17 + uint64_t(children) * 12 > w.remaining())
    return w.fail(whose + ": " + std::to_string(tiles) + " tiles and " + std::to_string(children) +
                  " children where " + std::to_string(w.remaining()) + " bytes remain");
  if (!w.skip(uint64_t(tiles) * 17, whose + ": its tiles")) return false;
  uint64_t leaves = 0;
  for (uint32_t c = 0; c < children; ++c)
    if (!w.skip(12, whose + ": a child's origin") ||
        !walkInternal(w, 5, compression, half, leaves, whose + "'s topology"))
      return false;
  if (blockPos && w.position() != blockPos)
    return w.fail(whose + ": its topology ends at byte " + std::to_string(w.position()) +
                  ", its descriptor says " + std::to_string(blockPos));
  for (uint64_t l = 0; l < leaves; ++l) {
    uint64_t values = 0;
    if (!walkMask(w, 64, whose + ": a leaf's value mask", &values) ||
        !walkValues(w, 512, values, 64, compression, half, whose + ": a leaf's values"))
      return false;
  }
  return true;
}

constexpr size_t kHeaderBytes = 8 + 4 + 4 + 4 + 1 + 36;  // magic to UUID

}  // namespace

VdbLayout walkVdbStructure(const std::string& bytes) {
  VdbLayout layout;
  Walk w(bytes);
  auto problem = [&](std::string message) {
    layout.problem = std::move(message);
    return layout;
  };
  int64_t magic = 0;
  uint32_t version = 0, major = 0, minor = 0;
  char hasOffsets = 0;
  if (!w.read(magic, "the header") || !w.read(version, "the header")) return problem(w.problem());
  if (magic != 0x56444220) return problem("no 'VDB' magic number");
  if (version < 222 || version > 224)
    return problem("file version " + std::to_string(version) + ", which lancer does not read (222 to 224)");
  if (!w.read(major, "the header") || !w.read(minor, "the header") || !w.read(hasOffsets, "the header") ||
      !w.skip(36, "the header's UUID"))
    return problem(w.problem());
  layout.indexed = hasOffsets != 0;
  if (!walkMetadata(w, "the file's metadata")) return problem(w.problem());
  uint32_t grids = 0;
  if (!w.read(grids, "the grid count")) return problem(w.problem());
  if (uint64_t(grids) * (hasOffsets ? 36 : 12) > w.remaining())
    return problem(std::to_string(grids) + " grids where " + std::to_string(w.remaining()) + " bytes remain");
  for (uint32_t g = 0; g < grids; ++g) {
    VdbLayout::Grid grid;
    grid.begin = w.position();
    std::string label = "grid " + std::to_string(g + 1) + "'s descriptor";
    if (!w.string(label + ": its name", &grid.name) || !w.string(label + ": its type", &grid.type) ||
        !w.string(label + ": its instance parent", &grid.instanceParent))
      return problem(w.problem());
    std::string whose = "grid " + quotedToken(grid.name);  // the file's bytes, shown printable
    // Every descriptor has the three positions; a stream's are 0.
    int64_t gridPos = 0, blockPos = 0, endPos = 0;
    grid.offsetsAt = w.position();
    if (!w.read(gridPos, whose + ": its position") || !w.read(blockPos, whose + ": its position") ||
        !w.read(endPos, whose + ": its position"))
      return problem(w.problem());
    if (hasOffsets) {
      // OpenVDB reads the grid right after its descriptor, whatever the offsets say.
      if (gridPos != int64_t(w.position()))
        return problem(whose + ": its data is said to begin at byte " + std::to_string(gridPos) +
                       ", its descriptor ends at " + std::to_string(w.position()));
      if (!(gridPos <= blockPos && blockPos <= endPos))
        return problem(whose + ": positions out of order (grid " + std::to_string(gridPos) + ", data " +
                       std::to_string(blockPos) + ", end " + std::to_string(endPos) + ")");
      if (uint64_t(endPos) > bytes.size())
        return problem(whose + ": its end at byte " + std::to_string(endPos) + ", beyond the file's " +
                       std::to_string(bytes.size()));
      grid.end = size_t(endPos);
    }
    uint32_t compression = 0;
    int halfFloat = -1;
    if (!w.read(compression, whose + ": its compression flags") ||
        !walkMetadata(w, whose + "'s metadata", &halfFloat))
      return problem(w.problem());
    if (hasOffsets && w.position() > grid.end)
      return problem(whose + ": its metadata runs past its end at byte " + std::to_string(grid.end));
    // The float grids, the only ones lancer reads, are walked to their end; OpenVDB is
    // never given the data of any other (vdb_file.cpp).
    const bool halfType = grid.type == "Tree_float_5_4_3_HalfFloat";
    if ((halfType || grid.type == "Tree_float_5_4_3") && grid.instanceParent.empty()) {
      if (halfFloat != -1 && halfFloat != int(halfType))
        return problem(whose + ": its type " + quotedToken(grid.type) +
                       " and its metadata disagree on half floats");
      if (!walkFloatGridData(w, compression, halfType, hasOffsets ? size_t(blockPos) : 0, whose))
        return problem(w.problem());
      if (hasOffsets && w.position() != grid.end)
        return problem(whose + ": its data ends at byte " + std::to_string(w.position()) +
                       ", its descriptor says " + std::to_string(grid.end));
      grid.walked = true;
      grid.end = w.position();
    }
    layout.grids.push_back(grid);
    if (!hasOffsets && !grid.walked) {
      // In a stream, the next descriptor follows this grid's data, which the walk does not
      // follow: the grids after it are not known.
      layout.unknownAfter = grid.name;
      break;
    }
    if (hasOffsets && !w.seek(endPos, whose + ": its end")) return problem(w.problem());
  }
  return layout;
}

std::string VdbLayout::Grid::valueType() const {
  if (type.rfind("Tree_", 0) != 0) return type;
  size_t end = type.find('_', 5);
  return type.substr(5, end == std::string::npos ? std::string::npos : end - 5);
}

std::string vdbStructureProblem(const std::string& bytes, std::vector<std::string>* gridNames) {
  VdbLayout layout = walkVdbStructure(bytes);
  if (gridNames)
    for (const VdbLayout::Grid& grid : layout.grids) gridNames->push_back(grid.name);
  return layout.problem;
}

std::string vdbGridFile(const std::string& bytes, const VdbLayout::Grid& grid, bool indexed) {
  const uint32_t noMetadata = 0, oneGrid = 1;
  std::string out = bytes.substr(0, kHeaderBytes);
  out.append(reinterpret_cast<const char*>(&noMetadata), 4);
  out.append(reinterpret_cast<const char*>(&oneGrid), 4);
  const size_t at = out.size();
  out.append(bytes, grid.begin, grid.end - grid.begin);
  // The three positions, moved with the grid (a stream's stay 0).
  const int64_t shift = int64_t(at) - int64_t(grid.begin);
  for (int k = 0; k < 3 && indexed; ++k) {
    int64_t position = 0;
    char* field = &out[at + (grid.offsetsAt - grid.begin) + 8 * size_t(k)];
    std::memcpy(&position, field, 8);
    position += shift;
    std::memcpy(field, &position, 8);
  }
  return out;
}

}  // namespace lancer
