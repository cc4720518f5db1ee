// "noise": one octave of Perlin gradient noise, as a blend of two colours.
//
//   {"type": "noise", "color1": 0, "color2": 1, "scale": 4, "space": "object"}
//
// t = 0.5 + 0.5 a n(P), n = noise::perlin in [-1, 1], P the texture-space point
// (solid.h: "space" "object" (default) or "world", "scale" 1, optional "transform"), a the
// octave weight of frequency 1 under the pixel footprint (noise.h: fades the noise to its
// mean once its features, of size 1, are smaller than 4 footprints; gone at 2).
// colour = (1 - t) color1 + t color2; the scalar (transparency, bump) is t, in [0, 1].
//   color1  colour at t = 0 (default 0)
//   color2  colour at t = 1 (default 1)
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/textures/noise.h"
#include "plugins/textures/solid.h"

namespace lancer::textures {

namespace {

class NoiseTexture final : public TwoColorSolid {
 public:
  explicit NoiseTexture(const Params& p) : TwoColorSolid(p) {}

  float evaluateScalar(const TextureQuery& q) const override {
    float a = noise::octaveWeight(1, space_.footprint(q));
    return a > 0 ? 0.5f + 0.5f * a * noise::perlin(space_.point(q)) : 0.5f;
  }
  bool usesFootprint() const override { return true; }  // octaves fade under the footprint
};

}  // namespace

LANCER_REGISTER_TYPE(Texture, "noise", [](const Params& p, BuildContext&) -> std::unique_ptr<Texture> {
  return std::make_unique<NoiseTexture>(p);
});

}  // namespace lancer::textures
