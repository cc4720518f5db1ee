#include "plugins/patches/patch_file.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace lancer {

namespace {

std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

// The file's lines with their one-based numbers, skipping blank lines and '#' comments.
struct Lines {
  std::vector<std::pair<int, std::string>> lines;
  int last = 0;  // number of the file's last line
  size_t next = 0;
  bool done() const { return next == lines.size(); }
};

Lines splitLines(const std::string& text) {
  Lines out;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    out.lines.emplace_back(number, t);
  }
  out.last = number;
  return out;
}

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

bool parsePositive(const std::string& s, long& value) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  value = std::strtol(s.c_str(), &end, 10);
  return *end == '\0' && errno == 0 && value > 0;
}

bool parseFinite(const std::string& s, double& value) {
  if (s.empty()) return false;
  char* end = nullptr;
  value = std::strtod(s.c_str(), &end);
  return *end == '\0' && std::isfinite(value);
}

}  // namespace

std::vector<bezier::Patch> parsePatchText(const std::string& text, const std::string& name) {
  Lines lines = splitLines(text);
  auto fail = [&](int line, const std::string& message) -> void {
    throw Error(name + ":" + std::to_string(line) + ": " + message);
  };
  auto take = [&](const std::string& what) -> const std::pair<int, std::string>& {
    if (lines.done()) fail(lines.last + 1, "unexpected end of file: expected " + what);
    return lines.lines[lines.next++];
  };
  auto count = [&](const std::string& what) {
    const auto& [line, s] = take(what);
    long n = 0;
    if (!parsePositive(s, n) || n > 10000000)
      fail(line, "expected " + what + " (one positive integer), got " + quotedToken(s));
    return n;
  };

  // Each patch and each vertex takes a line: a count is only believed as far as the lines
  // left, so that a corrupt one (a file of one line, "9999999") does not allocate gigabytes
  // before the reader finds the file too short.
  auto linesLeft = [&](long n) { return size_t(std::min<long>(n, long(lines.lines.size() - lines.next))); };
  long patchCount = count("a patch count");
  std::vector<std::array<long, 16>> indices;
  std::vector<int> patchLine;
  indices.reserve(linesLeft(patchCount));
  patchLine.reserve(linesLeft(patchCount));
  for (long p = 0; p < patchCount; ++p) {
    std::string which = "patch " + std::to_string(p + 1) + " of " + std::to_string(patchCount);
    const auto& [line, s] = take(which + " (16 vertex indices)");
    patchLine.push_back(line);
    indices.emplace_back();
    std::vector<std::string> f = fields(s);
    if (f.size() != 16)
      fail(line, which + ": expected 16 comma-separated vertex indices, got " + std::to_string(f.size()));
    for (int k = 0; k < 16; ++k)
      if (!parsePositive(f[k], indices[p][k]))
        fail(line, which + ": expected a positive integer vertex index, got " + quotedToken(f[k]));
  }

  long vertexCount = count("a vertex count");
  std::vector<Vec3d> vertices;
  vertices.reserve(linesLeft(vertexCount));
  for (long v = 0; v < vertexCount; ++v) {
    std::string which = "vertex " + std::to_string(v + 1) + " of " + std::to_string(vertexCount);
    const auto& [line, s] = take(which + " (x,y,z)");
    vertices.emplace_back();
    std::vector<std::string> f = fields(s);
    if (f.size() != 3) fail(line, which + ": expected 3 comma-separated coordinates x,y,z, got " + std::to_string(f.size()));
    for (int k = 0; k < 3; ++k)
      if (!parseFinite(f[k], vertices[v][k]))
        fail(line, which + ": expected a finite number, got " + quotedToken(f[k]));
  }
  if (!lines.done()) fail(lines.lines[lines.next].first, "unexpected content after the last vertex");

  std::vector<bezier::Patch> patches(patchCount);
  for (long p = 0; p < patchCount; ++p)
    for (int k = 0; k < 16; ++k) {
      long i = indices[p][k];
      if (i > vertexCount)
        fail(patchLine[p], "patch " + std::to_string(p + 1) + " of " + std::to_string(patchCount) + ": vertex index " +
                               std::to_string(i) + " is out of range (" + std::to_string(vertexCount) + " vertices)");
      patches[p][k] = vertices[i - 1];
    }
  return patches;
}

std::vector<bezier::Patch> readPatchFile(const std::string& path, const std::string& name) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(name + ": cannot open file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parsePatchText(buffer.str(), name);
}

}  // namespace lancer
