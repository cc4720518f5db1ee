// "marble": Perlin's marble (1985): stripes along an axis whose phase turbulence bends
// into veins, through a colour ramp.
//
//   {"type": "marble", "axis": "x", "frequency": 8, "amplitude": 5,
//    "colors": [[0.92,0.9,0.86], [0.88,0.86,0.82], [0.62,0.6,0.6], [0.15,0.15,0.2]],
//    "octaves": 6, "lacunarity": 2, "gain": 0.5, "scale": 1, "space": "object"}
//
// s = sin(frequency * P_axis + amplitude * turbulence(P) / S), t = 0.5 + 0.5 s, colour =
// ramp(t): piecewise linear through `colors` spaced evenly over [0, 1] (the first at
// t = 0, the last, the vein, at t = 1). turbulence / S is in [0, 1] (as in "turbulence";
// S = sum_i gain^i), so amplitude is the largest phase shift in radians. P is the
// texture-space point (solid.h: "space" "object" (default) or "world", "scale" 1,
// optional "transform").
// Antialiasing: the turbulence's octaves are clamped to the pixel footprint (noise.h);
// the stripes themselves (period 2 pi / frequency) fade to the ramp's mean colour over
// the sine's phases (and t to 0.5) by the same rule, as their period falls from 4 to 2
// footprints. The scalar (transparency, bump) is that t, in [0, 1].
//   axis        "x" (default), "y" or "z": the stripes vary along it
//   frequency   radians per unit along the axis, > 0 (default 8)
//   amplitude   phase shift of the turbulence, radians, >= 0 (default 5)
//   colors      2 or more colours (default the four above: white stone, a dark vein)
//   octaves, lacunarity, gain   of the turbulence (default 6, 2, 0.5)
#include <cmath>

#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/textures/noise.h"
#include "plugins/textures/solid.h"

namespace lancer::textures {

namespace {

class MarbleTexture final : public Texture {
 public:
  explicit MarbleTexture(const Params& p)
      : space_(p),
        fractal_(p),
        axis_(readAxis(p, "x")),
        frequency_(float(p.positive("frequency", 8.0))),
        amplitude_(float(p.nonNegative("amplitude", 5.0))),
        ramp_(readColorList(p, "colors",
                            {Color(0.92f, 0.9f, 0.86f), Color(0.88f, 0.86f, 0.82f), Color(0.62f, 0.6f, 0.6f),
                             Color(0.15f, 0.15f, 0.2f)})) {
    // The ramp's mean over a full period of the sine (t = 0.5 + 0.5 sin(phase), phase uniform).
    const int n = 1024;
    Color sum(0.f);
    for (int i = 0; i < n; ++i) sum += ramp_(0.5f + 0.5f * std::sin(2 * float(M_PI) * (i + 0.5f) / n));
    mean_ = sum / float(n);
  }

  Color evaluate(const TextureQuery& q) const override {
    float a;
    float t = blend(q, a);
    return a > 0 ? blendColors(mean_, ramp_(t), a) : mean_;
  }
  float evaluateScalar(const TextureQuery& q) const override {
    float a;
    float t = blend(q, a);
    return 0.5f + a * (t - 0.5f);
  }
  Color maxValue() const override { return ramp_.maxValue(); }
  bool usesFootprint() const override { return true; }  // octaves fade under the footprint

 private:
  SolidSpace space_;
  Fractal fractal_;
  int axis_;
  float frequency_, amplitude_;
  ColorRamp ramp_;
  Color mean_;

  // t before the fade, and the weight a of the stripes under the footprint.
  float blend(const TextureQuery& q, float& a) const {
    float w = space_.footprint(q);
    a = noise::octaveWeight(frequency_ / (2 * float(M_PI)), w);
    if (a == 0) return 0.5f;
    Vec3f P = space_.point(q);
    float phase = frequency_ * P[axis_] + (amplitude_ > 0 ? amplitude_ * fractal_.turbulence(P, w) : 0.0f);
    return 0.5f + 0.5f * std::sin(phase);
  }
};

}  // namespace

LANCER_REGISTER_TYPE(Texture, "marble", [](const Params& p, BuildContext&) -> std::unique_ptr<Texture> {
  return std::make_unique<MarbleTexture>(p);
});

}  // namespace lancer::textures
