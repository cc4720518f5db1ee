#include "plugins/hair/strand_files.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "core/error.h"
#include "core/geometry/mesh_data.h"
#include "core/paths.h"

namespace lancer::hair {

namespace {

[[noreturn]] void fail(const std::string& name, const std::string& message) {
  throw Error(name + ": " + message);
}

// Little-endian reads from a byte range whose size the caller has already checked.
class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  uint32_t u32() {
    uint32_t v = byte(0) | byte(1) << 8 | byte(2) << 16 | byte(3) << 24;
    at_ += 4;
    return v;
  }
  uint16_t u16() {
    uint16_t v = uint16_t(byte(0) | byte(1) << 8);
    at_ += 2;
    return v;
  }
  float f32() {
    uint32_t bits = u32();
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
  }
  Vec3f vec3() {
    float x = f32(), y = f32();
    return {x, y, f32()};
  }

 private:
  uint32_t byte(size_t k) const { return uint8_t(bytes_[at_ + k]); }
  std::string_view bytes_;
  size_t at_ = 0;
};

std::string plural(uint64_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// The array sizes a header announces against the bytes that follow it.
void checkSize(const std::string& name, uint64_t need, uint64_t have) {
  if (have < need)
    fail(name, "truncated: its header announces " + plural(need, "byte", "bytes") +
                   " of arrays, the file has " + std::to_string(have) + " after the header");
  if (have > need)
    fail(name, "has " + plural(have - need, "byte", "bytes") + " after the arrays its header announces");
}

void checkPoints(const Strands& s, const std::string& name) {
  for (size_t i = 0; i < s.points.size(); ++i) {
    const Vec3f& p = s.points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      fail(name, "point " + std::to_string(i) + " is not finite");
  }
  for (size_t i = 0; i < s.radii.size(); ++i)
    if (!(s.radii[i] >= 0) || !std::isfinite(s.radii[i]))
      fail(name, "the thickness of point " + std::to_string(i) + " is " + std::to_string(2 * s.radii[i]) +
                     " (it must be finite and >= 0)");
  for (size_t i = 0; i < s.colors.size(); ++i)
    if (!isFinite(s.colors[i])) fail(name, "the colour of point " + std::to_string(i) + " is not finite");
  for (size_t i = 0; i < s.transparency.size(); ++i)
    if (!(s.transparency[i] >= 0 && s.transparency[i] <= 1))
      fail(name, "the transparency of point " + std::to_string(i) + " is not in [0, 1]");
}

constexpr size_t kHairHeaderBytes = 128;
constexpr char kStrandsMagic[] = "LSTRAND1";
constexpr size_t kStrandsHeaderBytes = 8 + 12;

}  // namespace

Strands readHairFile(std::string_view bytes, const std::string& name) {
  if (bytes.size() < 4 || bytes.substr(0, 4) != "HAIR")
    fail(name, "not a .hair file (it does not begin with \"HAIR\")");
  if (bytes.size() < kHairHeaderBytes)
    fail(name, "truncated: the header needs 128 bytes, the file has " + std::to_string(bytes.size()));
  Reader header(bytes.substr(4));
  uint32_t strands = header.u32(), points = header.u32(), flags = header.u32(),
           defaultSegments = header.u32();
  float thickness = header.f32(), transparency = header.f32();
  Vec3f color = header.vec3();
  if (strands == 0) fail(name, "has no strands");
  if (!(flags & 2)) fail(name, "has no points array (flags bit 1 is not set)");
  if (flags & ~0x1fu)
    fail(name, "flags " + std::to_string(flags) + " set bits above 4, which the format does not define");

  const uint64_t perPoint = 12 + (flags & 4 ? 4 : 0) + (flags & 8 ? 4 : 0) + (flags & 16 ? 12 : 0);
  checkSize(name, (flags & 1 ? 2ull * strands : 0) + perPoint * points, bytes.size() - kHairHeaderBytes);

  // Before anything is allocated by the strand count: without a segments array the count
  // is bounded by nothing in the file's size (a 308-byte file asked for 2.7 GB).
  if (uint64_t(strands) * 2 > points)
    fail(name, "its header says " + plural(strands, "strand", "strands") + " and " +
                   plural(points, "point", "points") + ": a strand needs at least 2");

  Strands s;
  Reader r(bytes.substr(kHairHeaderBytes));
  s.counts.resize(strands);
  uint64_t total = 0;
  for (uint32_t k = 0; k < strands; ++k) {
    uint32_t segments = flags & 1 ? r.u16() : defaultSegments;
    if (segments == 0) fail(name, "strand " + std::to_string(k) + " has 0 segments");
    s.counts[k] = segments + 1;
    total += segments + 1;
  }
  if (total != points)
    fail(name, "its strands' segments add up to " + plural(total, "point", "points") + ", its header says " +
                   std::to_string(points));
  s.points.resize(points);
  for (Vec3f& p : s.points) p = r.vec3();
  if (flags & 4) {
    s.radii.resize(points);
    for (float& radius : s.radii) radius = 0.5f * r.f32();
  }
  if (flags & 8) {
    s.transparency.resize(points);
    for (float& t : s.transparency) t = r.f32();
  }
  if (flags & 16) {
    s.colors.resize(points);
    for (Color& c : s.colors) c = r.vec3();
  }
  // The header's defaults, used only where there is no array; a file that gives an array
  // may leave them unset, so only the defaults in use are checked.
  if (!(flags & 4)) {
    if (!(thickness >= 0) || !std::isfinite(thickness))
      fail(name, "its default thickness is " + std::to_string(thickness) + " (it must be finite and >= 0)");
    s.defaultRadius = 0.5f * thickness;
  }
  if (!(flags & 8)) {
    if (!(transparency >= 0 && transparency <= 1)) fail(name, "its default transparency is not in [0, 1]");
    s.defaultTransparency = transparency;
  }
  if (!(flags & 16)) {
    if (!isFinite(color)) fail(name, "its default colour is not finite");
    s.defaultColor = color;
    s.hasDefaultColor = true;
  }
  checkPoints(s, name);
  return s;
}

Strands readStrandsFile(std::string_view bytes, const std::string& name) {
  if (bytes.size() < 8 || bytes.substr(0, 8) != kStrandsMagic)
    fail(name, "not a .strands file (it does not begin with \"LSTRAND1\")");
  if (bytes.size() < kStrandsHeaderBytes)
    fail(name, "truncated: the header needs 20 bytes, the file has " + std::to_string(bytes.size()));
  Reader header(bytes.substr(8));
  uint32_t strands = header.u32(), points = header.u32(), flags = header.u32();
  if (strands == 0) fail(name, "has no strands");
  if (flags & ~0x3u)
    fail(name, "flags " + std::to_string(flags) + " set bits above 1, which the format does not define");
  const uint64_t perPoint = 12 + (flags & 1 ? 4 : 0) + (flags & 2 ? 12 : 0);
  checkSize(name, 4ull * strands + perPoint * points, bytes.size() - kStrandsHeaderBytes);

  Strands s;
  Reader r(bytes.substr(kStrandsHeaderBytes));
  s.counts.resize(strands);
  uint64_t total = 0;
  for (uint32_t k = 0; k < strands; ++k) {
    s.counts[k] = r.u32();
    if (s.counts[k] < 2)
      fail(name, "strand " + std::to_string(k) + " has " + plural(s.counts[k], "point", "points") +
                     " (at least 2)");
    total += s.counts[k];
  }
  if (total != points)
    fail(name, "its strands add up to " + plural(total, "point", "points") + ", its header says " +
                   std::to_string(points));
  s.points.resize(points);
  for (Vec3f& p : s.points) p = r.vec3();
  if (flags & 1) {
    s.radii.resize(points);
    for (float& radius : s.radii) radius = r.f32();
  }
  if (flags & 2) {
    s.colors.resize(points);
    for (Color& c : s.colors) c = r.vec3();
  }
  checkPoints(s, name);
  return s;
}

Strands loadStrandFile(const std::string& path, const std::string& name) {
  std::string ext = lowercaseExtension(path);
  if (ext != ".hair" && ext != ".strands")
    fail(name, ext.empty() ? "unsupported strand file (no extension; expected .hair or .strands)"
                           : "unsupported strand format '" + ext + "' (expected .hair or .strands)");
  std::string bytes = readFileBytes(path, name);
  return ext == ".hair" ? readHairFile(bytes, name) : readStrandsFile(bytes, name);
}

}  // namespace lancer::hair
