// "fbm": fractional Brownian motion (a sum of octaves of Perlin noise), as a blend of two
// colours.
//
//   {"type": "fbm", "octaves": 6, "lacunarity": 2, "gain": 0.5, "color1": 0, "color2": 1,
//    "scale": 4, "space": "object"}
//
// t = 0.5 + 0.5 fbm(P) / S, fbm(P) = sum_{i < octaves} gain^i a_i n(lacunarity^i P + o_i),
// S = sum_i gain^i (so t is in [0, 1]), n = noise::perlin, a_i the octave weights under
// the pixel footprint (noise.h: octave i fades out as its feature size 1/lacunarity^i
// falls from 4 to 2 footprints), P the texture-space point (solid.h: "space" "object"
// (default) or "world", "scale" 1, optional "transform").
// colour = (1 - t) color1 + t color2; the scalar (transparency, bump) is t.
//   octaves     number of octaves, 1..16 (default 6)
//   lacunarity  frequency ratio of successive octaves, > 1 (default 2)
//   gain        amplitude ratio of successive octaves, > 0 (default 0.5)
//   color1      colour at t = 0 (default 0)
//   color2      colour at t = 1 (default 1)
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "plugins/textures/solid.h"

namespace lancer::textures {

namespace {

class FbmTexture final : public TwoColorSolid {
 public:
  explicit FbmTexture(const Params& p) : TwoColorSolid(p), fractal_(p) {}

  float evaluateScalar(const TextureQuery& q) const override {
    return 0.5f + 0.5f * fractal_.fbm(space_.point(q), space_.footprint(q));
  }
  bool usesFootprint() const override { return true; }  // octaves fade under the footprint

 private:
  Fractal fractal_;
};

}  // namespace

LANCER_REGISTER_TYPE(Texture, "fbm", [](const Params& p, BuildContext&) -> std::unique_ptr<Texture> {
  return std::make_unique<FbmTexture>(p);
});

}  // namespace lancer::textures
