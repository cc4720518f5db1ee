#include "core/plugin/memory_budget.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/params/params.h"

namespace lancer {

namespace {
constexpr uint64_t kMax = std::numeric_limits<uint64_t>::max();
}

uint64_t saturatingMul(uint64_t a, uint64_t b) {
  if (a != 0 && b > kMax / a) return kMax;
  return a * b;
}

uint64_t saturatingAdd(uint64_t a, uint64_t b) {
  return b > kMax - a ? kMax : a + b;
}

uint64_t defaultMemoryLimit() {
  std::ifstream in("/proc/meminfo");
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string name;
    uint64_t kib = 0;
    if (fields >> name >> kib && name == "MemTotal:") return saturatingMul(kib, 1024) / 10 * 8;
  }
  return kMax;
}

uint64_t parseMemorySize(const std::string& text) {
  auto bad = [&]() -> uint64_t {
    throw Error("expected a memory size such as 512M, 8G or 1T, got '" + text + "'");
  };
  size_t i = 0;
  while (i < text.size() && (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '.')) ++i;
  if (i == 0) return bad();
  std::string number = text.substr(0, i), unit = text.substr(i);
  if (std::count(number.begin(), number.end(), '.') > 1 || number == ".") return bad();
  double value = std::strtod(number.c_str(), nullptr);
  double scale = 1;
  if (!unit.empty()) {
    const std::string prefixes = "KMGT";
    size_t p = prefixes.find(char(std::toupper(static_cast<unsigned char>(unit[0]))));
    if (p != std::string::npos) {
      scale = std::pow(1024.0, double(p + 1));
      unit = unit.substr(1);
      if (unit == "iB" || unit == "ib") unit.clear();
    }
    if (unit == "B" || unit == "b") unit.clear();
    if (!unit.empty()) return bad();
  }
  double bytes = value * scale;
  // Zero would mean "nothing fits"; beyond 2^63 is no machine's memory.
  if (!(bytes >= 1) || bytes > 9.2e18) return bad();
  return uint64_t(bytes);
}

std::string formatBytes(uint64_t bytes) {
  if (bytes < 1024) return std::to_string(bytes) + (bytes == 1 ? " byte" : " bytes");
  const char* units[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double value = double(bytes) / 1024;
  int u = 0;
  while (value >= 1024 && u < 5) value /= 1024, ++u;
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %s", value, units[u]);
  return text;
}

uint64_t triangleMeshBytes(uint64_t vertices, uint64_t triangles) {
  // 12 (position) + 12 (normal) + 8 (uv) bytes a vertex, 12 a triangle's indices, and
  // Embree's BVH: about 2 x 64 bytes a triangle at the peak of its build.
  return saturatingAdd(saturatingMul(vertices, 32), saturatingMul(triangles, 12 + 128));
}

void MemoryBudget::reserve(uint64_t bytes, const std::string& what, const Params& params,
                           const std::string& key) {
  if (bytes <= limit_ && reserved_ <= limit_ - bytes) {
    reserved_ += bytes;
    return;
  }
  std::string message = what + " would need " + formatBytes(bytes) + ", more than ";
  if (reserved_ == 0 || reserved_ >= limit_)
    message += "the memory limit of " + formatBytes(limit_);
  else
    message +=
        "the " + formatBytes(limit_ - reserved_) + " left of the memory limit of " + formatBytes(limit_);
  params.fail(key, message);
}

}  // namespace lancer
