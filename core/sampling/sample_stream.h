// Reproducible random numbers: every value is a hash of (seed, pixel, sample index,
// dimension), so a render is bit for bit the same whatever the thread count or the
// order in which tiles run. A SampleStream hands out the dimensions of one sample in
// sequence. Values are independent uniform numbers in [0, 1) (no stratification).
#pragma once
#include <cstdint>

#include "core/math/vec.h"

namespace lancer {

// SplitMix64's finaliser: a bijective 64-bit mixer with full avalanche.
inline uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

class SampleStream {
 public:
  SampleStream(uint64_t seed, uint64_t pixelIndex, uint32_t sampleIndex)
      : key_(mix64(mix64(mix64(seed + 0x9e3779b97f4a7c15ULL) ^ pixelIndex) ^ sampleIndex)) {}

  float next1D() {
    uint64_t bits = mix64(key_ ^ (uint64_t(dimension_++) * 0x9e3779b97f4a7c15ULL));
    // 24 random bits: exactly representable floats in [0, 1).
    return float(bits >> 40) * 0x1p-24f;
  }
  Vec2f next2D() {
    float a = next1D();
    return {a, next1D()};
  }
  uint32_t dimension() const { return dimension_; }

 private:
  uint64_t key_;
  uint32_t dimension_ = 0;
};

// Shirley-Chiu concentric map of the unit square to the unit disk.
inline Vec2f concentricDisk(Vec2f u) {
  float x = 2 * u.x - 1, y = 2 * u.y - 1;
  if (x == 0 && y == 0) return {0, 0};
  float r, theta;
  if (std::abs(x) > std::abs(y)) {
    r = x;
    theta = (kPi / 4) * (y / x);
  } else {
    r = y;
    theta = (kPi / 2) - (kPi / 4) * (x / y);
  }
  return {r * std::cos(theta), r * std::sin(theta)};
}

}  // namespace lancer
