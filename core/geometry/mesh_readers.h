// Internals of the mesh loaders, shared by mesh_io.cpp, obj_reader.cpp and ply_reader.cpp.
// Not part of the engine's interface: use loadMeshFile() from mesh_data.h.
#pragma once
#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/error.h"  // quotedToken, for the readers' messages
#include "core/geometry/mesh_data.h"

namespace lancer::meshio {

// `text` is the whole file; `name` is the display name used in every message.
MeshData readObj(std::string_view text, const std::string& name);
MeshData readPly(std::string_view bytes, const std::string& name);

// Throws lancer::Error("name:line: message"), or "name: message" when line is 0.
[[noreturn]] void fail(const std::string& name, size_t line, const std::string& message);

// "1 vertex", "4 vertices".
std::string countOf(uint64_t n, const char* singular, const char* plural);

inline bool isBlank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// The next blank-separated token in [p, end), advancing p past it; empty at the end.
inline std::string_view nextToken(const char*& p, const char* end) {
  while (p < end && isBlank(*p)) ++p;
  const char* start = p;
  while (p < end && !isBlank(*p)) ++p;
  return {start, size_t(p - start)};
}

enum class NumStatus { kOk, kNotNumber, kOutOfRange };

// Out of line: only reached for values that do not fit a float, which from_chars reports for
// harmless underflow (1e-50) as well as for real overflow.
NumStatus parseFloatOutOfRange(std::string_view s, float& out);

// Whole token must be a number. nan/inf are accepted here; callers decide whether a
// non-finite value is an error, so that they can name it as such.
inline NumStatus parseFloat(std::string_view s, float& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  // from_chars rejects an explicit plus sign, which some writers emit.
  if (b != e && *b == '+') {
    ++b;
    if (b != e && *b == '-') return NumStatus::kNotNumber;
  }
  auto [ptr, ec] = std::from_chars(b, e, out);
  if (ec == std::errc::result_out_of_range) return parseFloatOutOfRange({b, size_t(e - b)}, out);
  return ec == std::errc() && ptr == e && b != e ? NumStatus::kOk : NumStatus::kNotNumber;
}

inline bool parseInt(std::string_view s, int64_t& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') {
    ++b;
    if (b != e && *b == '-') return false;
  }
  auto [ptr, ec] = std::from_chars(b, e, out);
  return ec == std::errc() && ptr == e && b != e;
}

}  // namespace lancer::meshio
