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
// still uniform over the whole square (the permutation's rotation makes each sample's cell
// uniform: unbiased). Jittered sampling's error on smooth 2D
// integrands falls as n^-1 instead of n^-1/2.
#include <cmath>

#include "core/plugin/registry.h"
#include "core/sampling/sample_stream.h"

namespace lancer {

namespace {

// Element i of a pseudo-random permutation of [0, n) keyed by p: Kensler's hash-based
// permutation ("Correlated Multi-Jittered Sampling", Pixar 2013). The steps (xor with the
// key, multiplication by odd numbers, xor with the value's own bits shifted right, all kept
// below the mask w = 2^k - 1 >= n - 1) are a bijection of the k-bit integers; a value that
// falls in [n, 2^k) is mapped again ("cycle walking") until it lands in [0, n): following
// i's cycle it must come back into [0, n), since i itself is there. The final rotation by
// the key makes each element exactly uniform over [0, n) as the key varies.
uint32_t permutationElement(uint32_t i, uint32_t n, uint32_t p) {
  if (n <= 1) return 0;
  uint32_t w = n - 1;
  w |= w >> 1, w |= w >> 2, w |= w >> 4, w |= w >> 8, w |= w >> 16;
  do {
    i ^= p;
    i *= 0xe170893du;
    i ^= p >> 16;
    i ^= (i & w) >> 4;
    i ^= p >> 8;
    i *= 0x0929eb3fu;
    i ^= p >> 23;
    i ^= (i & w) >> 1;
    i *= 1u | p >> 27;
    i *= 0x6935fa69u;
    i ^= (i & w) >> 11;
    i *= 0x74dcb303u;
    i ^= (i & w) >> 2;
    i *= 0x9e501cc3u;
    i ^= (i & w) >> 2;
    i *= 0xc860a3dfu;
    i &= w;
    i ^= i >> 5;
  } while (i >= n);
  return uint32_t((uint64_t(i) + p) % n);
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
    point.index = index < strata_ ? index : index % strata_;  // render() asks for index < spp only
    return SampleStream(this, point);
  }

  float get1D(const SamplePoint& point, uint32_t dimension) const override {
    uint32_t cell = permutationElement(uint32_t(point.index), strata_, uint32_t(cellKey(point, dimension)));
    return (float(cell) + jitter(point, dimension)) / float(strata_) * kBelowOne;
  }

  Vec2f get2D(const SamplePoint& point, uint32_t dimension) const override {
    uint32_t cell =
        permutationElement(uint32_t(point.index), columns_ * rows_, uint32_t(cellKey(point, dimension)));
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
