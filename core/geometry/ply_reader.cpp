// Stanford PLY reader (see mesh_io.cpp for what is accepted). Header errors name their line;
// ascii data errors name their line too; binary data errors name the element entry, 0-based
// like the PLY's own vertex indices.
#include <bit>
#include <cmath>
#include <cstring>

#include "core/geometry/mesh_readers.h"

namespace lancer::meshio {
namespace {

enum class Type : uint8_t { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

struct TypeName {
  std::string_view name;
  Type type;
};
constexpr TypeName kTypeNames[] = {
    {"char", Type::kInt8},     {"int8", Type::kInt8},       {"uchar", Type::kUint8},
    {"uint8", Type::kUint8},   {"short", Type::kInt16},     {"int16", Type::kInt16},
    {"ushort", Type::kUint16}, {"uint16", Type::kUint16},   {"int", Type::kInt32},
    {"int32", Type::kInt32},   {"uint", Type::kUint32},     {"uint32", Type::kUint32},
    {"float", Type::kFloat32}, {"float32", Type::kFloat32}, {"double", Type::kFloat64},
    {"float64", Type::kFloat64}};

size_t sizeOf(Type t) {
  constexpr size_t kSizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
  return kSizes[int(t)];
}
bool isInteger(Type t) { return t != Type::kFloat32 && t != Type::kFloat64; }

struct Property {
  std::string name;
  Type type;
  bool list = false;
  Type countType = Type::kUint8;
  size_t line;
};

struct Element {
  std::string name;
  uint64_t count;
  size_t line;
  std::vector<Property> props;
};

enum class Format { kAscii, kBinaryLittle, kBinaryBig };

// What a vertex property is used for; indices into Reader::values_.
enum Role : int8_t { kSkip = -1, kX, kY, kZ, kNx, kNy, kNz, kU, kV, kRoles };

class PlyParser {
 public:
  PlyParser(std::string_view bytes, const std::string& name) : bytes_(bytes), name_(name) {}

  MeshData parse() {
    parseHeader();
    planVertices();
    planFaces();
    if (format_ == Format::kAscii) {
      readAscii();
    } else {
      readBinary();
    }
    if (out_.indices.empty()) fail(name_, 0, "no triangles");
    return std::move(out_);
  }

 private:
  // ---- header ----

  // The next line (of the header or of ascii data) as [begin, end) without its line break;
  // false at the end of the file.
  bool nextLine(const char*& begin, const char*& end) {
    if (pos_ >= bytes_.size()) return false;
    begin = bytes_.data() + pos_;
    const void* nl = std::memchr(begin, '\n', bytes_.size() - pos_);
    end = nl ? static_cast<const char*>(nl) : bytes_.data() + bytes_.size();
    pos_ = size_t(end - bytes_.data()) + (nl ? 1 : 0);
    ++line_;
    return true;
  }

  void parseHeader() {
    const char *b, *e;
    if (!nextLine(b, e) || trimmed(b, e) != "ply") {
      fail(name_, 1, "not a PLY file (the first line is not 'ply')");
    }
    bool haveFormat = false;
    for (;;) {
      if (!nextLine(b, e)) fail(name_, 0, "file ends inside the PLY header (no 'end_header')");
      std::string_view key = nextToken(b, e);
      if (key == "comment" || key == "obj_info" || key.empty()) continue;
      if (key == "end_header") break;
      if (key == "format") {
        std::string_view fmt = nextToken(b, e), version = nextToken(b, e);
        if (haveFormat) fail(name_, line_, "second 'format' line");
        if (fmt == "ascii") {
          format_ = Format::kAscii;
        } else if (fmt == "binary_little_endian") {
          format_ = Format::kBinaryLittle;
        } else if (fmt == "binary_big_endian") {
          format_ = Format::kBinaryBig;
        } else {
          fail(name_, line_,
               "unsupported PLY format " + quotedToken(fmt) +
                   " (expected ascii, binary_little_endian or binary_big_endian)");
        }
        if (version.empty() || !nextToken(b, e).empty()) {
          fail(name_, line_, "malformed format line (expected 'format " + std::string(fmt) +
                                 " 1.0')");
        }
        if (version != "1.0") fail(name_, line_, "unsupported PLY version " + quotedToken(version));
        haveFormat = true;
      } else if (key == "element") {
        if (!haveFormat) fail(name_, line_, "'element' before the 'format' line");
        std::string_view elementName = nextToken(b, e), count = nextToken(b, e);
        int64_t n;
        if (elementName.empty() || !parseInt(count, n) || n < 0 || !nextToken(b, e).empty()) {
          fail(name_, line_, "malformed element line (expected 'element NAME COUNT')");
        }
        // Two of either would leave us guessing which one the faces index.
        if ((elementName == "vertex" || elementName == "face") && find(elementName)) {
          fail(name_, line_, "second element " + quotedToken(elementName));
        }
        elements_.push_back({std::string(elementName), uint64_t(n), line_, {}});
      } else if (key == "property") {
        parseProperty(b, e);
      } else {
        fail(name_, line_, "unknown header keyword " + quotedToken(key));
      }
    }
    if (!haveFormat) fail(name_, line_, "no 'format' line before 'end_header'");
  }

  void parseProperty(const char* b, const char* e) {
    if (elements_.empty()) fail(name_, line_, "property before any 'element' line");
    Property p;
    p.line = line_;
    std::string_view tok = nextToken(b, e);
    if (tok == "list") {
      p.list = true;
      p.countType = typeOf(nextToken(b, e));
      if (!isInteger(p.countType)) fail(name_, line_, "list count type must be an integer type");
      tok = nextToken(b, e);
    }
    p.type = typeOf(tok);
    std::string_view propName = nextToken(b, e);
    if (propName.empty() || !nextToken(b, e).empty()) {
      fail(name_, line_,
           p.list ? "malformed property line (expected 'property list COUNTTYPE TYPE NAME')"
                  : "malformed property line (expected 'property TYPE NAME')");
    }
    p.name = propName;
    elements_.back().props.push_back(std::move(p));
  }

  Type typeOf(std::string_view tok) {
    for (const TypeName& t : kTypeNames) {
      if (t.name == tok) return t.type;
    }
    if (tok.empty()) fail(name_, line_, "malformed property line (missing type)");
    fail(name_, line_, "unknown property type " + quotedToken(tok));
  }

  static std::string_view trimmed(const char* b, const char* e) {
    while (b < e && isBlank(*b)) ++b;
    while (e > b && isBlank(e[-1])) --e;
    return {b, size_t(e - b)};
  }

  // ---- what to keep ----

  const Element* find(std::string_view elementName) const {
    for (const Element& el : elements_) {
      if (el.name == elementName) return &el;
    }
    return nullptr;
  }

  int propIndex(const Element& el, std::string_view propName) const {
    for (size_t i = 0; i < el.props.size(); ++i) {
      if (el.props[i].name == propName) return int(i);
    }
    return -1;
  }

  void planVertices() {
    const Element* v = find("vertex");
    if (!v) fail(name_, 0, "the PLY header has no element 'vertex'");
    if (v->count > UINT32_MAX) fail(name_, v->line, "too many vertices for 32-bit indices");
    vertexCount_ = v->count;
    roles_.assign(v->props.size(), kSkip);
    auto scalar = [&](const char* propName) {
      int i = propIndex(*v, propName);
      return i >= 0 && !v->props[i].list ? i : -1;
    };
    const char* xyz[] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      int i = scalar(xyz[k]);
      if (i < 0) fail(name_, v->line, "element 'vertex' has no property " + quotedToken(xyz[k]));
      roles_[i] = Role(kX + k);
    }
    // Partial normals or uvs are left alone rather than guessed at.
    int nx = scalar("nx"), ny = scalar("ny"), nz = scalar("nz");
    if (nx >= 0 && ny >= 0 && nz >= 0) {
      roles_[nx] = kNx, roles_[ny] = kNy, roles_[nz] = kNz;
      hasNormals_ = true;
    }
    const char* uvNames[][2] = {{"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"},
                                {"texture_s", "texture_t"}};
    for (auto& pair : uvNames) {
      int u = scalar(pair[0]), t = scalar(pair[1]);
      if (u >= 0 && t >= 0) {
        roles_[u] = kU, roles_[t] = kV;
        hasUvs_ = true;
        break;
      }
    }
  }

  void planFaces() {
    const Element* f = find("face");
    if (!f) return;  // reported as "no triangles" once the vertices proved fine
    faceList_ = propIndex(*f, "vertex_indices");
    if (faceList_ < 0) faceList_ = propIndex(*f, "vertex_index");
    if (faceList_ < 0 || !f->props[faceList_].list) {
      fail(name_, f->line, "element 'face' has no list property 'vertex_indices'");
    }
    const Property& p = f->props[faceList_];
    if (!isInteger(p.type)) fail(name_, p.line, "vertex indices must have an integer type");
  }

  // Fewer bytes than count entries could possibly take: a corrupt count must not make us
  // reserve gigabytes before we find out.
  template <typename T>
  void reserveFor(std::vector<T>& v, uint64_t count, size_t perEntry) {
    uint64_t possible = (bytes_.size() - pos_) / std::max<size_t>(perEntry, 1);
    v.reserve(size_t(std::min(count, possible)));
  }

  void startVertices(const Element& el, size_t minBytes) {
    reserveFor(out_.positions, el.count, minBytes);
    if (hasNormals_) reserveFor(out_.normals, el.count, minBytes);
    if (hasUvs_) reserveFor(out_.uvs, el.count, minBytes);
  }

  void storeVertex() {
    out_.positions.push_back({values_[kX], values_[kY], values_[kZ]});
    if (hasNormals_) out_.normals.push_back({values_[kNx], values_[kNy], values_[kNz]});
    if (hasUvs_) out_.uvs.push_back({values_[kU], values_[kV]});
  }

  // Fan triangulation, keeping the polygon's winding.
  void storeFace() {
    for (size_t i = 1; i + 1 < polygon_.size(); ++i) {
      out_.indices.insert(out_.indices.end(), {polygon_[0], polygon_[i], polygon_[i + 1]});
    }
  }

  std::string faceSizeMessage(uint64_t n) const {
    return "face has " + countOf(n, "vertex", "vertices") + ", needs at least 3";
  }
  std::string indexMessage(int64_t index) const {
    return "vertex index " + std::to_string(index) + " out of range (" +
           countOf(vertexCount_, "vertex", "vertices") + ")";
  }

  // ---- ascii data: one element entry per line ----

  void readAscii() {
    for (const Element& el : elements_) {
      bool isVertex = el.name == "vertex", isFace = &el == find("face");
      if (isVertex) startVertices(el, 2 * el.props.size());
      if (isFace) reserveFor(out_.indices, 3 * el.count, 8);
      for (uint64_t i = 0; i < el.count && !el.props.empty(); ++i) {
        const char *b, *e;
        do {
          if (!nextLine(b, e)) {
            // line_ is now the file's last line: a final line break does not start another.
            fail(name_, line_,
                 "unexpected end of file in element " + quotedToken(el.name) + " (read " + std::to_string(i) +
                     " of " + std::to_string(el.count) + ")");
          }
        } while (trimmed(b, e).empty());
        for (size_t j = 0; j < el.props.size(); ++j) {
          const Property& p = el.props[j];
          if (!p.list) {
            float value = asciiFloat(b, e, el, p);
            if (isVertex && roles_[j] != kSkip) values_[roles_[j]] = value;
            continue;
          }
          int64_t n = asciiInt(b, e, el, p);
          if (n < 0) fail(name_, line_, "negative list length " + std::to_string(n));
          if (isFace && int(j) == faceList_) {
            if (n < 3) fail(name_, line_, faceSizeMessage(uint64_t(n)));
            polygon_.clear();
            for (int64_t k = 0; k < n; ++k) {
              int64_t index = asciiInt(b, e, el, p);
              if (index < 0 || uint64_t(index) >= vertexCount_) {
                fail(name_, line_, indexMessage(index));
              }
              polygon_.push_back(uint32_t(index));
            }
          } else {
            for (int64_t k = 0; k < n; ++k) asciiFloat(b, e, el, p);
          }
        }
        if (!nextToken(b, e).empty()) {
          fail(name_, line_, "too many values for element " + quotedToken(el.name));
        }
        if (isVertex) storeVertex();
        if (isFace) storeFace();
      }
    }
  }

  std::string_view asciiToken(const char*& b, const char* e, const Element& el, const Property& p) {
    std::string_view tok = nextToken(b, e);
    if (tok.empty()) {
      fail(name_, line_,
           "missing value for property " + quotedToken(p.name) + " of element " + quotedToken(el.name));
    }
    return tok;
  }

  float asciiFloat(const char*& b, const char* e, const Element& el, const Property& p) {
    std::string_view tok = asciiToken(b, e, el, p);
    float value;
    NumStatus status = parseFloat(tok, value);
    if (status == NumStatus::kNotNumber) {
      fail(name_, line_, "expected a number, got " + quotedToken(tok));
    }
    // Only values we keep must be finite: a NaN confidence is the scanner's business.
    if (el.name == "vertex" && (status == NumStatus::kOutOfRange || !std::isfinite(value)) &&
        roles_[&p - el.props.data()] != kSkip) {
      fail(name_, line_, "non-finite value " + quotedToken(tok) + " for property " + quotedToken(p.name));
    }
    return value;
  }

  int64_t asciiInt(const char*& b, const char* e, const Element& el, const Property& p) {
    std::string_view tok = asciiToken(b, e, el, p);
    int64_t value;
    if (!parseInt(tok, value)) fail(name_, line_, "expected an integer, got " + quotedToken(tok));
    return value;
  }

  // ---- binary data ----

  void readBinary() {
    bool swap = (format_ == Format::kBinaryLittle) != (std::endian::native == std::endian::little);
    const uint8_t* p = reinterpret_cast<const uint8_t*>(bytes_.data()) + pos_;
    const uint8_t* end = reinterpret_cast<const uint8_t*>(bytes_.data()) + bytes_.size();
    for (const Element& el : elements_) {
      bool isVertex = el.name == "vertex", isFace = &el == find("face");
      size_t minBytes = 0;
      for (const Property& prop : el.props) {
        minBytes += sizeOf(prop.list ? prop.countType : prop.type);
      }
      if (isVertex) startVertices(el, minBytes);
      if (isFace) reserveFor(out_.indices, 3 * el.count, minBytes + 12);
      for (uint64_t i = 0; i < el.count; ++i) {
        auto need = [&](uint64_t bytes) {
          if (uint64_t(end - p) < bytes) {
            fail(name_, 0,
                 "unexpected end of binary data in element " + quotedToken(el.name) + " (read " +
                     std::to_string(i) + " of " + std::to_string(el.count) + ")");
          }
        };
        for (size_t j = 0; j < el.props.size(); ++j) {
          const Property& prop = el.props[j];
          size_t size = sizeOf(prop.type);
          if (!prop.list) {
            need(size);
            if (isVertex && roles_[j] != kSkip) {
              double value = readNumber(prop.type, p, swap);
              values_[roles_[j]] = float(value);
              if (!std::isfinite(values_[roles_[j]])) {
                fail(name_, 0,
                     "binary data: vertex " + std::to_string(i) + ": non-finite value for property " +
                         quotedToken(prop.name));
              }
            }
            p += size;
            continue;
          }
          need(sizeOf(prop.countType));
          double count = readNumber(prop.countType, p, swap);
          p += sizeOf(prop.countType);
          if (count < 0) {
            fail(name_, 0, "binary data: " + el.name + " " + std::to_string(i) +
                               ": negative list length " + std::to_string(int64_t(count)));
          }
          uint64_t n = uint64_t(count);
          need(n * size);  // n < 2^32, so this cannot overflow
          if (isFace && int(j) == faceList_) {
            if (n < 3) {
              fail(name_, 0, "binary data: face " + std::to_string(i) + " has " +
                                 countOf(n, "vertex", "vertices") + ", needs at least 3");
            }
            polygon_.clear();
            for (uint64_t k = 0; k < n; ++k, p += size) {
              double index = readNumber(prop.type, p, swap);
              if (index < 0 || index >= double(vertexCount_)) {
                fail(name_, 0, "binary data: face " + std::to_string(i) + ": " +
                                   indexMessage(int64_t(index)));
              }
              polygon_.push_back(uint32_t(index));
            }
          } else {
            p += n * size;
          }
        }
        if (isVertex) storeVertex();
        if (isFace) storeFace();
      }
    }
  }

  // Every PLY scalar converts to double exactly, integers up to 32 bits included.
  static double readNumber(Type t, const uint8_t* p, bool swap) {
    switch (t) {
      case Type::kInt8: return double(int8_t(p[0]));
      case Type::kUint8: return double(p[0]);
      case Type::kInt16: return double(int16_t(load<uint16_t>(p, swap)));
      case Type::kUint16: return double(load<uint16_t>(p, swap));
      case Type::kInt32: return double(int32_t(load<uint32_t>(p, swap)));
      case Type::kUint32: return double(load<uint32_t>(p, swap));
      case Type::kFloat32: return double(std::bit_cast<float>(load<uint32_t>(p, swap)));
      case Type::kFloat64: return std::bit_cast<double>(load<uint64_t>(p, swap));
    }
    return 0;
  }

  template <typename U>
  static U load(const uint8_t* p, bool swap) {
    U u;
    std::memcpy(&u, p, sizeof u);  // unaligned, so no pointer cast
    if (swap) u = byteswap(u);
    return u;
  }

  template <typename U>
  static U byteswap(U u) {
    if constexpr (sizeof(U) == 2) return U(__builtin_bswap16(u));
    if constexpr (sizeof(U) == 4) return U(__builtin_bswap32(u));
    if constexpr (sizeof(U) == 8) return U(__builtin_bswap64(u));
  }

  std::string_view bytes_;
  const std::string& name_;
  size_t pos_ = 0;   // read position in bytes_
  size_t line_ = 0;  // lines read so far (header, then ascii data)
  Format format_ = Format::kAscii;
  std::vector<Element> elements_;
  std::vector<Role> roles_;  // per vertex property
  bool hasNormals_ = false, hasUvs_ = false;
  int faceList_ = -1;  // index of vertex_indices among the face properties
  uint64_t vertexCount_ = 0;
  float values_[kRoles] = {};
  std::vector<uint32_t> polygon_;
  MeshData out_;
};

}  // namespace

MeshData readPly(std::string_view bytes, const std::string& name) {
  return PlyParser(bytes, name).parse();
}

}  // namespace lancer::meshio
