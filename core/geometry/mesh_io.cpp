/* Triangle mesh files, read by hand so that every error names its file and line.

   Accepted, chosen by the file extension (case-insensitive):
   - .obj (Wavefront): v, vt, vn and f lines (obj_reader.cpp). Faces may be v, v/vt, v//vn or
     v/vt/vn, with absolute or negative (relative) indices; polygons are fan-triangulated.
     Every other keyword (o, g, s, usemtl, mtllib, l, p, ...) is ignored, as are comments.
   - .ply (Stanford): ascii 1.0, binary_little_endian 1.0 and binary_big_endian 1.0
     (ply_reader.cpp). Positions x y z, optional normals nx ny nz and texture coordinates
     (u v, s t, texture_u texture_v or texture_s texture_t) of any scalar type; faces from the
     list property vertex_indices (or vertex_index), fan-triangulated. Other properties and
     elements are skipped.
   Not supported: OBJ line continuations ('\'), curves and surfaces; PLY tristrips. */
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <system_error>

#include "core/error.h"
#include "core/geometry/mesh_data.h"
#include "core/geometry/mesh_readers.h"
#include "core/paths.h"

namespace lancer {
namespace meshio {

void fail(const std::string& name, size_t line, const std::string& message) {
  if (line == 0) throw Error(name + ": " + message);
  throw Error(name + ":" + std::to_string(line) + ": " + message);
}

std::string countOf(uint64_t n, const char* singular, const char* plural) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural);
}

NumStatus parseFloatOutOfRange(std::string_view s, float& out) {
  // The double range tells underflow from overflow without strtof, whose decimal point
  // follows the process locale.
  double d = 0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), d);
  if (ptr != s.data() + s.size()) return NumStatus::kNotNumber;
  if (ec == std::errc::result_out_of_range) {
    // Beyond even double: the sign of the exponent says which way.
    size_t e = s.find_first_of("eE");
    if (e == std::string_view::npos || e + 1 >= s.size() || s[e + 1] != '-') {
      return NumStatus::kOutOfRange;
    }
    out = s[0] == '-' ? -0.0f : 0.0f;
    return NumStatus::kOk;
  }
  if (ec != std::errc()) return NumStatus::kNotNumber;
  if (std::abs(d) > double(std::numeric_limits<float>::max())) return NumStatus::kOutOfRange;
  out = float(d);
  return NumStatus::kOk;
}

}  // namespace meshio

std::string readFileBytes(const std::string& path, const std::string& name) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    meshio::fail(name, 0, "cannot open file (" + std::generic_category().message(errno) + ")");
  }
  std::string data;
  std::error_code ec;
  uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec) data.reserve(size_t(size));
  // A read loop rather than one fread of file_size bytes: the size is only a hint (the file
  // may be a pipe, or change while we read).
  char buffer[1 << 16];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) data.append(buffer, n);
  int readErrno = std::ferror(f) ? errno : 0;
  std::fclose(f);
  if (readErrno != 0) {
    meshio::fail(name, 0, "cannot read file (" + std::generic_category().message(readErrno) + ")");
  }
  return data;
}

MeshData loadMeshFile(const std::string& path, const std::string& displayName) {
  std::string ext = lowercaseExtension(path);
  if (ext != ".obj" && ext != ".ply") {
    meshio::fail(displayName, 0,
                 ext.empty() ? "unsupported mesh file (no extension; expected .obj or .ply)"
                             : "unsupported mesh format '" + ext + "' (expected .obj or .ply)");
  }
  std::string data = readFileBytes(path, displayName);
  return ext == ".obj" ? meshio::readObj(data, displayName) : meshio::readPly(data, displayName);
}

}  // namespace lancer
