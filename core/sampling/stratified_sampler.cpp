// "stratified": jittered stratification per pixel, padded across dimensions (the
// stratified sampler of pbrt, with any spp).
//
//   "film": {"sampler": "stratified", "spp": 16}
//
// Each single dimension is cut into n = spp equal strata, each pair of dimensions (next2D) into
// a grid of a x b cells, a = ceil(sqrt(n)), b = ceil(n / a) (n itself when n is a perfect
// square). Sample s of a pixel takes cell pi(s) of that dimension, at a uniform random point
// inside it, where pi is a pseudo-random permutation of the cells drawn by a hash of (seed,
// pixel, dimension): the strata are shuffled independently per dimension ("padding"), so
// the dimensions are not correlated. With a x b > n some cells stay empty; every sample is
// still uniform over the whole square (unbiased). Jittered sampling's error on smooth 2D
// integrands falls as n^-1 instead of n^-1/2.
#include <cmath>

#include "core/plugin/registry.h"
#include "core/sampling/sample_stream.h"

namespace lancer {

namespace {

// A pseudo-random permutation of [0, n) keyed by `key`, evaluated at i (Kensler 2013's
// construction): a bijection of the k-bit integers, k = ceil(log2 n), made of invertible
// steps (xor with a constant, multiplication by an odd number, xor-shifts, all modulo 2^k),
// applied again to any value that falls in [n, 2^k) ("cycle walking") until it lands in
// [0, n). Following i's cycle of the bijection it must come back to i itself, so it stops.
uint32_t permutationElement(uint32_t i, uint32_t n, uint64_t key) {
  if (n <= 1) return 0;
  uint32_t mask = n - 1;
  mask |= mask >> 1, mask |= mask >> 2, mask |= mask >> 4, mask |= mask >> 8, mask |= mask >> 16;
  const uint32_t k0 = uint32_t(key), k1 = uint32_t(key >> 32) | 1u;
  do {
    i ^= k0 & mask;
    i = (i * k1) & mask;
    i ^= (i & mask) >> 4;
    i = (i * 0x2c1b3c6du) & mask;  // odd
    i ^= (i << 3) & mask;
    i = (i * ((k1 ^ 0x297a2d38u) | 1u)) & mask;
    i ^= i >> 7;
    i ^= (k0 >> 16) & mask;
  } while (i >= n);
  return i;
}

class StratifiedSampler final : public Sampler {
 public:
  void prepare(int width, int, int spp, uint64_t seed) override {
    width_ = uint64_t(width);
    seed_ = seed;
    strata_ = uint32_t(std::max(spp, 1));
    columns_ = uint32_t(std::ceil(std::sqrt(double(strata_))));
    rows_ = (strata_ + columns_ - 1) / columns_;
  }

  SampleStream stream(int x, int y, uint32_t index) const override {
    SamplePoint point;
    point.key = SampleStream::independentKey(seed_, uint64_t(y) * width_ + uint64_t(x), 0);  // the pixel's
    point.index = index;
    return SampleStream(this, point);
  }

  float get1D(const SamplePoint& point, uint32_t dimension) const override {
    uint32_t cell = permutationElement(uint32_t(point.index), strata_, cellKey(point, dimension));
    return (float(cell) + jitter(point, dimension)) / float(strata_) * kBelowOne;
  }

  Vec2f get2D(const SamplePoint& point, uint32_t dimension) const override {
    uint32_t cell = permutationElement(uint32_t(point.index), columns_ * rows_, cellKey(point, dimension));
    return {(float(cell % columns_) + jitter(point, dimension)) / float(columns_) * kBelowOne,
            (float(cell / columns_) + jitter(point, dimension + 1)) / float(rows_) * kBelowOne};
  }

 private:
  // Rounding of (cell + u) / n may reach 1: one ulp below keeps every value in [0, 1).
  static constexpr float kBelowOne = 0x1.fffffep-1f;

  static uint64_t cellKey(const SamplePoint& point, uint32_t dimension) {
    return mix64(point.key ^ (uint64_t(dimension + 1) * 0xd1342543de82ef95ULL));
  }
  static float jitter(const SamplePoint& point, uint32_t dimension) {
    return SampleStream::independent(mix64(point.key + point.index), dimension);
  }

  uint64_t width_ = 0, seed_ = 0;
  uint32_t strata_ = 1, columns_ = 1, rows_ = 1;
};

}  // namespace

LANCER_REGISTER_TYPE(Sampler, "stratified", [](const Params&, BuildContext&) -> std::unique_ptr<Sampler> {
  return std::make_unique<StratifiedSampler>();
});

}  // namespace lancer
