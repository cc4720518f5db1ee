// Small helpers the grammar, the timed systems and the turtle share: reading text, writing
// numbers and bytes into one-line messages, hashing.
#pragma once
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "core/sampling/sample_stream.h"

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

// The stochastic draws' and the branch hashes' mixer: core's SplitMix64 finaliser after
// the generator's increment (so that 0 does not map to 0).
inline uint64_t hashStep(uint64_t x) {
  return ::lancer::mix64(x + 0x9e3779b97f4a7c15ull);
}

}  // namespace lancer::lsystem
