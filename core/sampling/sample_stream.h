// The samples of a camera path, and the film's sampler ("film.sampler") that places them.
//
// A SampleStream hands out the dimensions of one sample in sequence: next1D() takes one,
// next2D() two that belong together (a point on a light, a BSDF direction), which a
// low-discrepancy sampler stratifies jointly. Every value is a deterministic function of
// (seed, pixel, sample index, dimension), so a render is bit for bit the same whatever
// the thread count or the order in which tiles run.
//
// A stream made with SampleStream(seed, pixel, index) gives independent uniform numbers
// (a hash per dimension): the "independent" sampler, and what passes and tests use. The
// film's other samplers are Sampler plugins (category "sampler"; core ships "stratified"
// and "zsobol", core/sampling/*.cpp), which the stream calls through one pointer.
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

// 24 random bits of a 64-bit hash: an exactly representable float in [0, 1).
inline float unitFloat(uint64_t bits) {
  return float(bits >> 40) * 0x1p-24f;
}

// What a sampler keeps of one sample: a hash of (seed, pixel, index) and a sampler-specific
// index (zsobol: the sample's Morton-ordered position among all the image's samples).
struct SamplePoint {
  uint64_t key = 0;
  uint64_t index = 0;
};

class SampleStream;

// film.sampler. One object per scene; render() calls prepare() once before the first tile,
// then stream() and the get functions from every worker thread (they must be const and
// pure: the same arguments give the same values).
class Sampler {
 public:
  virtual ~Sampler() = default;
  // The film's size, the samples a pixel this render takes, and film.seed.
  virtual void prepare(int width, int height, int spp, uint64_t seed) = 0;
  // The stream of sample `index` of pixel (x, y).
  virtual SampleStream stream(int x, int y, uint32_t index) const = 0;
  // Dimension `dimension` (get2D: `dimension` and the next) of the sample at `point`.
  virtual float get1D(const SamplePoint& point, uint32_t dimension) const = 0;
  virtual Vec2f get2D(const SamplePoint& point, uint32_t dimension) const = 0;
};

class SampleStream {
 public:
  SampleStream() = default;  // independent values under key 0 (a placeholder to assign to)
  // Independent uniform numbers for sample `sampleIndex` of pixel `pixelIndex`.
  SampleStream(uint64_t seed, uint64_t pixelIndex, uint32_t sampleIndex)
      : point_{independentKey(seed, pixelIndex, sampleIndex), 0} {}
  // The values of `sampler` at `point` (Sampler::stream makes these).
  SampleStream(const Sampler* sampler, SamplePoint point) : sampler_(sampler), point_(point) {}

  static uint64_t independentKey(uint64_t seed, uint64_t pixelIndex, uint32_t sampleIndex) {
    return mix64(mix64(mix64(seed + 0x9e3779b97f4a7c15ULL) ^ pixelIndex) ^ sampleIndex);
  }
  // The independent value of dimension `dimension` under `key`.
  static float independent(uint64_t key, uint32_t dimension) {
    return unitFloat(mix64(key ^ (uint64_t(dimension) * 0x9e3779b97f4a7c15ULL)));
  }

  float next1D() {
    if (sampler_) return sampler_->get1D(point_, dimension_++);
    return independent(point_.key, dimension_++);
  }
  Vec2f next2D() {
    if (sampler_) {
      Vec2f u = sampler_->get2D(point_, dimension_);
      dimension_ += 2;
      return u;
    }
    float a = next1D();
    return {a, next1D()};
  }
  uint32_t dimension() const { return dimension_; }

 private:
  const Sampler* sampler_ = nullptr;  // null: independent values
  SamplePoint point_;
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
