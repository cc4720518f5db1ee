#include "plugins/volumes/vdb_structure.h"

#include <cstdint>
#include <cstring>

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

// A metadata table: a count, then (name, type, sized value) entries of 12 bytes at least.
bool walkMetadata(Walk& w, const std::string& whose) {
  uint32_t count = 0;
  if (!w.read(count, whose + ": the entry count")) return false;
  if (uint64_t(count) * 12 > w.remaining())
    return w.fail(whose + ": " + std::to_string(count) + " entries where " + std::to_string(w.remaining()) +
                  " bytes remain");
  for (uint32_t i = 0; i < count; ++i) {
    uint32_t size = 0;
    if (!w.string(whose + ": a name") || !w.string(whose + ": a type name") ||
        !w.read(size, whose + ": a value size") || !w.skip(size, whose + ": a value"))
      return false;
  }
  return true;
}

}  // namespace

std::string vdbStructureProblem(const std::string& bytes, std::vector<std::string>* gridNames) {
  Walk w(bytes);
  int64_t magic = 0;
  uint32_t version = 0, major = 0, minor = 0;
  char hasOffsets = 0;
  if (!w.read(magic, "the header") || !w.read(version, "the header")) return w.problem();
  if (magic != 0x56444220 || version < 222 || version > 224) return "";  // not modelled: OpenVDB decides
  if (!w.read(major, "the header") || !w.read(minor, "the header") || !w.read(hasOffsets, "the header") ||
      !w.skip(36, "the header's UUID"))
    return w.problem();
  if (!walkMetadata(w, "the file's metadata")) return w.problem();
  uint32_t grids = 0;
  if (!w.read(grids, "the grid count")) return w.problem();
  if (uint64_t(grids) * (hasOffsets ? 36 : 12) > w.remaining())
    return std::to_string(grids) + " grids where " + std::to_string(w.remaining()) + " bytes remain";
  for (uint32_t g = 0; g < grids; ++g) {
    std::string name, label = "grid " + std::to_string(g + 1) + "'s descriptor";
    if (!w.string(label + ": its name", &name) || !w.string(label + ": its type") ||
        !w.string(label + ": its instance parent"))
      return w.problem();
    if (gridNames) gridNames->push_back(name);
    std::string whose = "grid " + quotedToken(name);  // the file's bytes, shown printable
    int64_t gridPos = 0, blockPos = 0, endPos = 0;
    if (hasOffsets) {
      if (!w.read(gridPos, whose + ": its position") || !w.read(blockPos, whose + ": its position") ||
          !w.read(endPos, whose + ": its position"))
        return w.problem();
      if (!(gridPos <= blockPos && blockPos <= endPos))
        return whose + ": positions out of order (grid " + std::to_string(gridPos) + ", data " +
               std::to_string(blockPos) + ", end " + std::to_string(endPos) + ")";
      if (!w.seek(gridPos, whose + ": its data")) return w.problem();
    }
    uint32_t compression = 0;
    if (!w.read(compression, whose + ": its compression flags") || !walkMetadata(w, whose + "'s metadata"))
      return w.problem();
    if (!hasOffsets) break;  // a stream: the grid's data follows, unindexed
    if (!w.seek(endPos, whose + ": its end")) return w.problem();
  }
  return "";
}

}  // namespace lancer
