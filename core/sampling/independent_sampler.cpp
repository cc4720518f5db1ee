// "independent": independent uniform numbers, a hash of (film.seed, pixel, sample index,
// dimension) each (core/sampling/sample_stream.h). No stratification: the error falls as
// spp^-1/2; the reference the other samplers are measured against, and the sampler of
// lancer's images before film.sampler existed (bit for bit).
//
//   "film": {"sampler": "independent"}
#include "core/plugin/registry.h"
#include "core/sampling/sample_stream.h"

namespace lancer {

namespace {

class IndependentSampler final : public Sampler {
 public:
  void prepare(int width, int, int, uint64_t seed) override {
    width_ = uint64_t(width);
    seed_ = seed;
  }
  // The stream's own hash: no call through the sampler per dimension.
  SampleStream stream(int x, int y, uint32_t index) const override {
    return SampleStream(seed_, uint64_t(y) * width_ + uint64_t(x), index);
  }
  float get1D(const SamplePoint& point, uint32_t dimension) const override {
    return SampleStream::independent(point.key, dimension);
  }
  Vec2f get2D(const SamplePoint& point, uint32_t dimension) const override {
    return {SampleStream::independent(point.key, dimension),
            SampleStream::independent(point.key, dimension + 1)};
  }

 private:
  uint64_t width_ = 0, seed_ = 0;
};

}  // namespace

LANCER_REGISTER_TYPE(Sampler, "independent", [](const Params&, BuildContext&) -> std::unique_ptr<Sampler> {
  return std::make_unique<IndependentSampler>();
});

}  // namespace lancer
