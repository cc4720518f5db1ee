// "regular": the seed's solid texture for regular patterns with a slight random
// perturbation (3.6.4):
//
//   T(x,y,z) = fact * sin(2 pi (a x + b/10 (c random(x,y,z) + 1 + cos(2 pi d y))))
//
//   {"type": "regular", "fact": 1, "a": 4, "b": 1, "c": 1, "d": 1, "color1": 0, "color2": 1,
//    "scale": 1, "space": "object"}
//
// (x, y, z) is the texture-space point (solid.h: "space" "object" (default) or "world",
// "scale" 1, optional "transform"); random(x,y,z) is lancer's gradient noise
// noise::perlin(x, y, z) in [-1, 1] (the seed asks for a smooth random function of the
// point; one octave, not footprint-clamped). t = 0.5 + 0.5 T / fact is in [0, 1]; colour =
// (1 - t) color1 + t color2, and the scalar (transparency, bump) is t. fact scales T
// only, so it cancels from t: it stays for the seed's formula. Not antialiased: a, d
// are the seed's frequencies and the pattern aliases once 1/a nears the pixel footprint.
//   fact    amplitude of T, non-zero (default 1)
//   a       stripes per unit along x (default 4)
//   b       strength of the perturbation, phase shift in tenths of a period (default 1)
//   c       weight of the random term within it (default 1)
//   d       frequency of the cosine along y (default 1)
//   color1  colour at t = 0 (default 0); color2  colour at t = 1 (default 1)
#include <cmath>

#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/textures/noise.h"
#include "plugins/textures/solid.h"

namespace lancer::textures {

namespace {

class RegularTexture final : public TwoColorSolid {
 public:
  explicit RegularTexture(const Params& p)
      : TwoColorSolid(p),
        fact_(float(p.number("fact", 1.0))),
        a_(float(p.number("a", 4.0))),
        b_(float(p.number("b", 1.0))),
        c_(float(p.number("c", 1.0))),
        d_(float(p.number("d", 1.0))) {
    if (fact_ == 0) p.fail("fact", "expected a non-zero number, got 0");
  }

  float evaluateScalar(const TextureQuery& q) const override {
    Vec3f P = space_.point(q);
    const float twoPi = 2 * float(M_PI);
    float T =
        fact_ *
        std::sin(twoPi * (a_ * P.x + b_ / 10 * (c_ * noise::perlin(P) + 1 + std::cos(twoPi * d_ * P.y))));
    return 0.5f + 0.5f * T / fact_;
  }

 private:
  float fact_, a_, b_, c_, d_;
};

}  // namespace

LANCER_REGISTER_TYPE(Texture, "regular", [](const Params& p, BuildContext&) -> std::unique_ptr<Texture> {
  return std::make_unique<RegularTexture>(p);
});

}  // namespace lancer::textures
