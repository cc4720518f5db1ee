// "zsobol": Owen-scrambled Sobol points, spread over the pixels in Morton order so that
// the error left in an image is blue noise (Ahmed and Wonka 2020; the ZSobol sampler of
// pbrt-v4). The default of film.sampler.
//
//   "film": {"sampler": "zsobol", "spp": 64}
//
// Every pair of dimensions (next2D) is the 2D Sobol (0, 2)-sequence of core/sampling/sobol.h,
// Owen-scrambled with a seed of its own (film.seed and the dimension), and so is every
// single dimension (its first coordinate). Sample s of pixel (x, y) has the index
//   m = morton(x, y) * 2^k + s,   k = ceil(log2(spp)),
// among all the image's samples: the samples of a pixel form one aligned block of 2^k
// indices, a (0, k, 2)-net, and neighbouring pixels' blocks together form larger nets. Before
// it indexes the sequence, m is scrambled per dimension by permuting its base-4 digits, each
// digit with one of the 24 permutations of {0, 1, 2, 3} drawn by a hash of the digits
// above it and of the dimension (with an odd k, the lowest bit is a base-2 digit flipped by
// a hash). A permutation that depends only on the digits above maps blocks onto blocks, so
// each pixel still receives a whole net in every dimension, while which net it receives is
// decorrelated between dimensions (without it, every dimension of a pixel would draw the same
// Sobol indices and the dimensions would be correlated). The digits of the pixel are
// permuted with hashes of the seed alone, once a sample; the sample's own digits with hashes
// of the dimension too.
//
// The quality is best at a power-of-two spp; with other counts each dimension takes spp of
// the 2^k points of the pixel's block (another subset in each, as the sample's digits are
// permuted per dimension), each point still uniform: unbiased. The indices are kept to the
// 32 bits of the sequence: when the image's longer side exceeds 2^floor((32 - k) / 2)
// pixels, the Morton code covers tiles of that side, and the tile's position goes into the
// scrambling seeds instead.
#include <algorithm>
#include <array>

#include "core/error.h"
#include "core/plugin/registry.h"
#include "core/sampling/sample_stream.h"
#include "core/sampling/sobol.h"

namespace lancer {

namespace {

// Spreads the low 16 bits of v to the even bits.
uint32_t spreadBits(uint32_t v) {
  v &= 0xffffu;
  v = (v | (v << 8)) & 0x00ff00ffu;
  v = (v | (v << 4)) & 0x0f0f0f0fu;
  v = (v | (v << 2)) & 0x33333333u;
  return (v | (v << 1)) & 0x55555555u;
}

int ceilLog2(uint64_t v) {
  int k = 0;
  while ((uint64_t(1) << k) < v) ++k;
  return k;
}

// The 24 permutations of {0, 1, 2, 3}, in lexicographic order.
const std::array<std::array<uint8_t, 4>, 24> kDigitPermutations = [] {
  std::array<std::array<uint8_t, 4>, 24> table{};
  std::array<uint8_t, 4> p{0, 1, 2, 3};
  for (auto& row : table) {
    row = p;
    std::next_permutation(p.begin(), p.end());
  }
  return table;
}();

class ZSobolSampler final : public Sampler {
 public:
  void prepare(int width, int height, int spp, uint64_t seed) override {
    log2Spp_ = ceilLog2(uint64_t(std::max(spp, 1)));
    int log2Res = ceilLog2(uint64_t(std::max({width, height, 1})));
    levels_ = std::min(log2Res, (32 - log2Spp_) / 2);  // Morton levels within 32 index bits
    sampleDigits_ = (log2Spp_ + 1) / 2;  // the digits of the sample index (with its base-2 digit)
    digits_ = levels_ + sampleDigits_;
    seed_ = mix64(seed ^ 0x5a4f42ULL);
  }

  SampleStream stream(int x, int y, uint32_t index) const override {
    const uint32_t mask = (1u << levels_) - 1;
    uint64_t morton = (uint64_t(spreadBits(uint32_t(y) & mask)) << 1) | spreadBits(uint32_t(x) & mask);
    // The tile beyond the Morton code's reach (none below 2^(32 - k) samples a side).
    uint64_t tile = (uint64_t(uint32_t(x) >> levels_) << 32) | (uint32_t(y) >> levels_);
    uint64_t key = tile ? mix64(seed_ ^ mix64(tile)) : seed_;
    // render() asks for index < spp <= 2^k only; a larger one is kept off the pixel's bits.
    uint64_t mortonIndex = (morton << log2Spp_) | (index & ((uint64_t(1) << log2Spp_) - 1));
    // The pixel's digits are permuted once a sample, with the same hashes in every
    // dimension: the pixel draws the same block of indices in each (its samples' order
    // within it is permuted per dimension, and each dimension has its own Owen scramble).
    uint64_t pixelPart = permuteDigits(mortonIndex, key, sampleDigits_, digits_);
    SamplePoint point;
    point.key = key;
    point.index = (pixelPart << 32) | mortonIndex;
    return SampleStream(this, point);
  }

  float get1D(const SamplePoint& point, uint32_t dimension) const override {
    uint64_t key = dimensionKey(point, dimension);
    uint32_t i = scrambledIndex(point, key);
    return sobol::toUnit(sobol::owenScrambleReversed(sobol::firstDimensionReversed(i), uint32_t(key >> 32)));
  }

  Vec2f get2D(const SamplePoint& point, uint32_t dimension) const override {
    uint64_t key = dimensionKey(point, dimension);
    uint32_t i = scrambledIndex(point, key);
    return {
        sobol::toUnit(sobol::owenScrambleReversed(sobol::firstDimensionReversed(i), uint32_t(key))),
        sobol::toUnit(sobol::owenScrambleReversed(sobol::secondDimensionReversed(i), uint32_t(key >> 32)))};
  }

 private:
  static uint64_t dimensionKey(const SamplePoint& point, uint32_t dimension) {
    return mix64(point.key ^ (uint64_t(dimension + 1) * 0x9e3779b97f4a7c15ULL));
  }

  // Enough of a hash for drawing one of 24 permutations from the high bits: two multiply-xorshift
  // rounds (half of mix64), on a key that is random already.
  static uint64_t digitHash(uint64_t v) {
    v *= 0xd1342543de82ef95ULL;
    v ^= v >> 32;
    return v * 0x9e3779b97f4a7c15ULL;
  }

  // The base-4 digits first..last-1 of the Morton index (digit d at bit 2d, or 2d - 1 with
  // an odd k, whose bit 0 is a base-2 digit of its own), each permuted by one of the 24
  // permutations drawn by a hash of the digits above it and `key`.
  uint64_t permuteDigits(uint64_t mortonIndex, uint64_t key, int first, int last) const {
    const int odd = log2Spp_ & 1;
    uint64_t result = 0;
    for (int d = std::max(first, odd); d < last; ++d) {
      int shift = 2 * d - odd;
      uint64_t digit = (mortonIndex >> shift) & 3;
      uint64_t h = digitHash((mortonIndex >> (shift + 2)) ^ key);
      result |= uint64_t(kDigitPermutations[size_t(((h >> 32) * 24) >> 32)][digit]) << shift;
    }
    return result;
  }

  // The sequence index of a sample in one dimension: the pixel's permuted digits, then the
  // sample's own, permuted with that dimension's key.
  uint32_t scrambledIndex(const SamplePoint& point, uint64_t key) const {
    uint64_t mortonIndex = point.index & 0xffffffffu;
    uint64_t result = (point.index >> 32) | permuteDigits(mortonIndex, key, 0, sampleDigits_);
    if (log2Spp_ & 1) result |= (mortonIndex & 1) ^ (digitHash((mortonIndex >> 1) ^ key) >> 63);
    return uint32_t(result);
  }

  int log2Spp_ = 0, levels_ = 0, sampleDigits_ = 0, digits_ = 0;
  uint64_t seed_ = 0;
};

}  // namespace

LANCER_REGISTER_TYPE(Sampler, "zsobol", [](const Params&, BuildContext&) -> std::unique_ptr<Sampler> {
  return std::make_unique<ZSobolSampler>();
});

}  // namespace lancer
