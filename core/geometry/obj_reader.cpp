// Wavefront OBJ reader (see mesh_io.cpp for what is accepted).
#include <cmath>
#include <cstring>

#include "core/geometry/mesh_readers.h"

namespace lancer::meshio {
namespace {

constexpr uint32_t kNone = UINT32_MAX;
// Keeps every real index below kNone, so (vt, vn) pairs never collide with "absent".
constexpr size_t kMaxCount = UINT32_MAX - 1;

// One face corner, 0-based; vt and vn are kNone when the face does not give them.
struct Corner {
  uint32_t v, vt, vn;
};

enum Kind { kPosition = 0, kUv = 1, kNormal = 2 };
constexpr const char* kSingular[] = {"vertex", "texture coordinate", "normal"};
constexpr const char* kPlural[] = {"vertices", "texture coordinates", "normals"};

// A positive index beyond what was defined so far. OBJ readers disagree on whether faces may
// refer ahead, so we allow it and check against the final counts.
struct ForwardRef {
  size_t line;
  int64_t index;  // as written
  Kind kind;
};

class ObjParser {
 public:
  ObjParser(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  MeshData parse() {
    const char* p = text_.data();
    const char* end = p + text_.size();
    while (p < end) {
      ++line_;
      const char* eol = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
      if (!eol) eol = end;
      const char* hash = static_cast<const char*>(std::memchr(p, '#', size_t(eol - p)));
      parseLine(p, hash ? hash : eol);
      p = eol == end ? end : eol + 1;
    }
    for (const ForwardRef& r : forward_) {
      if (uint64_t(r.index) > count(r.kind)) outOfRange(r.line, r.index, r.kind);
    }
    if (corners_.empty()) fail(name_, 0, "no triangles");
    return build();
  }

 private:
  void parseLine(const char* p, const char* end) {
    std::string_view key = nextToken(p, end);
    if (key == "v") {
      float c[7];
      readNumbers(p, end, "v", c, 3, 7);
      positions_.push_back({c[0], c[1], c[2]});
      checkCount(positions_.size(), kPosition);
    } else if (key == "vt") {
      float c[3] = {0, 0, 0};  // v and w are optional (1D and 3D textures)
      readNumbers(p, end, "vt", c, 1, 3);
      uvs_.push_back({c[0], c[1]});
      checkCount(uvs_.size(), kUv);
    } else if (key == "vn") {
      float c[3];
      readNumbers(p, end, "vn", c, 3, 3);
      normals_.push_back({c[0], c[1], c[2]});
      checkCount(normals_.size(), kNormal);
    } else if (key == "f") {
      parseFace(p, end);
    }
    // Anything else (o, g, s, usemtl, mtllib, l, p, vp, curves...) does not describe
    // triangles; rejecting it would refuse files that render fine elsewhere.
  }

  // Reads between minCount and maxCount numbers, all finite (an extra w or vertex colour
  // is ignored by the caller but still has to be a number).
  void readNumbers(const char*& p, const char* end, const char* key, float* out, int minCount,
                   int maxCount) {
    int n = 0;
    for (std::string_view tok = nextToken(p, end); !tok.empty(); tok = nextToken(p, end)) {
      if (n == maxCount) {
        fail(name_, line_, std::string("'") + key + "' takes at most " +
                               countOf(maxCount, "number", "numbers"));
      }
      float value;
      NumStatus status = parseFloat(tok, value);
      if (status == NumStatus::kNotNumber) {
        fail(name_, line_, "expected a number, got " + quotedToken(tok));
      }
      if (status == NumStatus::kOutOfRange || !std::isfinite(value)) {
        fail(name_, line_, "non-finite coordinate " + quotedToken(tok));
      }
      out[n++] = value;
    }
    if (n < minCount) {
      fail(name_, line_,
           std::string("'") + key + "' needs " + (minCount < maxCount ? "at least " : "") +
               countOf(minCount, "number", "numbers") + ", got " + std::to_string(n));
    }
  }

  void parseFace(const char* p, const char* end) {
    polygon_.clear();
    for (std::string_view tok = nextToken(p, end); !tok.empty(); tok = nextToken(p, end)) {
      polygon_.push_back(parseCorner(tok));
    }
    if (polygon_.size() < 3) {
      fail(name_, line_, "face has " + countOf(polygon_.size(), "vertex", "vertices") +
                             ", needs at least 3");
    }
    // A fan around the first corner keeps the winding of the polygon.
    for (size_t i = 1; i + 1 < polygon_.size(); ++i) {
      corners_.push_back(polygon_[0]);
      corners_.push_back(polygon_[i]);
      corners_.push_back(polygon_[i + 1]);
    }
  }

  // "v", "v/vt", "v//vn" or "v/vt/vn".
  Corner parseCorner(std::string_view tok) {
    std::string_view part[3];
    int parts = 0;
    size_t start = 0;
    for (;;) {
      size_t slash = tok.find('/', start);
      if (parts == 3) malformed(tok);
      part[parts++] = tok.substr(start, slash == std::string_view::npos ? slash : slash - start);
      if (slash == std::string_view::npos) break;
      start = slash + 1;
    }
    // Only vt may be left empty, and only when vn follows ("1//3").
    if (part[0].empty() || (parts >= 2 && part[parts - 1].empty())) malformed(tok);
    Corner c{resolve(part[0], tok, kPosition), kNone, kNone};
    if (parts >= 2 && !part[1].empty()) c.vt = resolve(part[1], tok, kUv);
    if (parts == 3) c.vn = resolve(part[2], tok, kNormal);
    return c;
  }

  uint32_t resolve(std::string_view digits, std::string_view tok, Kind kind) {
    int64_t index;
    if (!parseInt(digits, index)) malformed(tok);
    if (index == 0) {
      fail(name_, line_,
           std::string(kSingular[kind]) + " index 0 is invalid (OBJ indices start at 1)");
    }
    uint64_t defined = count(kind);
    if (index < 0) {
      if (uint64_t(-index) > defined) outOfRange(line_, index, kind);
      return uint32_t(int64_t(defined) + index);
    }
    if (uint64_t(index) > kMaxCount) outOfRange(line_, index, kind);
    if (uint64_t(index) > defined) forward_.push_back({line_, index, kind});
    return uint32_t(index - 1);
  }

  uint64_t count(Kind kind) const {
    return kind == kPosition ? positions_.size() : kind == kUv ? uvs_.size() : normals_.size();
  }

  void checkCount(size_t n, Kind kind) {
    if (n > kMaxCount) fail(name_, line_, std::string("too many ") + kPlural[kind]);
  }

  [[noreturn]] void malformed(std::string_view tok) {
    fail(name_, line_, "malformed face vertex " + quotedToken(tok));
  }

  [[noreturn]] void outOfRange(size_t line, int64_t index, Kind kind) {
    fail(name_, line, std::string(kSingular[kind]) + " index " + std::to_string(index) +
                          " out of range (" + countOf(count(kind), kSingular[kind], kPlural[kind]) +
                          ")");
  }

  // OBJ indexes positions, uvs and normals separately; MeshData has one index. Positions keep
  // their file order and index; a position used with different (vt, vn) pairs is duplicated
  // for each further pair, so files without vt/vn in their faces come out unchanged.
  // Corners without a uv get (0, 0); corners without a normal, in a file whose other faces
  // have them, get the mean unit normal of their faces (as TriangleMesh does when a mesh has
  // no normals at all), and (0, 0, 1) when that is degenerate.
  MeshData build() {
    MeshData out;
    bool anyUv = false, anyNormal = false;
    for (const Corner& c : corners_) {
      anyUv |= c.vt != kNone;
      anyNormal |= c.vn != kNone;
    }
    out.indices.reserve(corners_.size());
    if (!anyUv && !anyNormal) {
      out.positions = std::move(positions_);
      for (const Corner& c : corners_) out.indices.push_back(c.v);
      return out;
    }

    size_t n = positions_.size();
    out.positions = positions_;
    if (anyUv) out.uvs.assign(n, Vec2f(0, 0));
    if (anyNormal) out.normals.assign(n, Vec3f(0, 0, 0));
    std::vector<uint8_t> assigned(n, 0);
    std::vector<uint64_t> pairOf(n);         // the (vt, vn) pair of position i's own slot
    std::vector<uint8_t> normalMissing(n, 1);  // unreferenced positions get one too
    // Further (vt, vn) pairs of each position, chained per position: a position rarely has
    // more than a handful, and chains beat a hash map of every corner by several times.
    struct Variant {
      uint64_t pair;
      uint32_t index, next;
    };
    std::vector<uint32_t> firstVariant(n, kNone);
    std::vector<Variant> variants;

    auto setAttributes = [&](uint32_t i, const Corner& c) {
      if (anyUv && c.vt != kNone) out.uvs[i] = uvs_[c.vt];
      if (anyNormal) {
        normalMissing[i] = c.vn == kNone;
        if (c.vn != kNone) out.normals[i] = normals_[c.vn];
      }
    };
    for (const Corner& c : corners_) {
      uint64_t pair = uint64_t(c.vt) << 32 | c.vn;
      uint32_t index = c.v;
      if (!assigned[c.v]) {
        assigned[c.v] = 1;
        pairOf[c.v] = pair;
        setAttributes(index, c);
      } else if (pairOf[c.v] != pair) {
        uint32_t e = firstVariant[c.v];
        while (e != kNone && variants[e].pair != pair) e = variants[e].next;
        if (e != kNone) {
          index = variants[e].index;
        } else {
          if (out.positions.size() >= kMaxCount) fail(name_, 0, "too many distinct vertices");
          index = uint32_t(out.positions.size());
          variants.push_back({pair, index, firstVariant[c.v]});
          firstVariant[c.v] = uint32_t(variants.size() - 1);
          out.positions.push_back(positions_[c.v]);
          if (anyUv) out.uvs.push_back(Vec2f(0, 0));
          if (anyNormal) out.normals.push_back(Vec3f(0, 0, 0));
          normalMissing.push_back(1);
          setAttributes(index, c);
        }
      }
      out.indices.push_back(index);
    }
    if (anyNormal) fillMissingNormals(out, normalMissing);
    return out;
  }

  static void fillMissingNormals(MeshData& out, const std::vector<uint8_t>& missing) {
    bool any = false;
    for (uint8_t m : missing) any |= m != 0;
    if (!any) return;
    for (size_t t = 0; t + 2 < out.indices.size(); t += 3) {
      const uint32_t* tri = &out.indices[t];
      Vec3f n = cross(out.positions[tri[1]] - out.positions[tri[0]],
                      out.positions[tri[2]] - out.positions[tri[0]]);
      float len = length(n);
      if (!(len > 0) || !std::isfinite(len)) continue;
      for (int k = 0; k < 3; ++k) {
        if (missing[tri[k]]) out.normals[tri[k]] += n / len;
      }
    }
    for (size_t i = 0; i < missing.size(); ++i) {
      if (!missing[i]) continue;
      float len = length(out.normals[i]);
      out.normals[i] = len > 0 && std::isfinite(len) ? out.normals[i] / len : Vec3f(0, 0, 1);
    }
  }

  std::string_view text_;
  const std::string& name_;
  size_t line_ = 0;
  std::vector<Vec3f> positions_, normals_;
  std::vector<Vec2f> uvs_;
  std::vector<Corner> corners_;  // three per triangle
  std::vector<Corner> polygon_;  // the face being read, reused across lines
  std::vector<ForwardRef> forward_;
};

}  // namespace

MeshData readObj(std::string_view text, const std::string& name) {
  return ObjParser(text, name).parse();
}

}  // namespace lancer::meshio
