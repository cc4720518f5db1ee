// Small helpers the grammar, the timed systems and the turtle share: reading text, writing
// numbers and bytes into one-line messages, hashing.
#pragma once
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

namespace lancer::lsystem {

constexpr double kRadians = M_PI / 180;

inline size_t skipSpaces(const std::string& s, size_t i, size_t end) {
  while (i < end && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  return i;
}

// Letters, digits and '_', not starting with a digit: a parameter's or a constant's name.
inline bool isName(const std::string& name) {
  if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) return false;
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

// "%g": 1, 0.75, 1e+30, -inf.
inline std::string formatNumber(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

// splitmix64's finaliser: the stochastic draws and the branch hashes.
inline uint64_t mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

}  // namespace lancer::lsystem
