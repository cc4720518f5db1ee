// "wood": concentric growth rings about an axis, their radius perturbed by turbulence.
//
//   {"type": "wood", "axis": "y", "rings": 8, "amplitude": 0.6,
//    "light": [0.8,0.6,0.38], "dark": [0.45,0.26,0.12],
//    "octaves": 4, "lacunarity": 2, "gain": 0.5, "scale": 1, "space": "object"}
//
// r = distance of P from the axis (the line through the texture-space origin), t =
// ring = frac(rings * r + amplitude * turbulence(P) / S), colour = (1 - t) light + t dark
// (each ring goes from early, light wood to late, dark wood, then jumps back).
// turbulence / S is in [0, 1] (as in "turbulence"; S = sum_i gain^i), so amplitude is the
// largest shift in rings. P is the texture-space point (solid.h: "space" "object" (default)
// or "world", "scale" 1, optional "transform").
// Antialiasing: the turbulence's octaves are clamped to the pixel footprint (noise.h);
// the rings (spacing 1 / rings) fade to the mean colour (and t to 0.5) by the same rule,
// as their spacing falls from 4 to 2 footprints. The scalar (transparency, bump) is t.
//   axis        "x", "y" (default) or "z": the trunk's axis
//   rings       rings per unit of radius, > 0 (default 8)
//   amplitude   shift of the rings by turbulence, in rings, >= 0 (default 0.6)
//   light, dark the colours at t = 0 and t -> 1 (defaults above)
//   octaves, lacunarity, gain   of the turbulence (default 4, 2, 0.5)
#include <cmath>

#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/textures/noise.h"
#include "plugins/textures/solid.h"

namespace lancer::textures {

namespace {

class WoodTexture final : public Texture {
 public:
  explicit WoodTexture(const Params& p)
      : space_(p),
        fractal_(p, 4),
        axis_(readAxis(p, "y")),
        rings_(float(p.positive("rings", 8.0))),
        amplitude_(float(p.nonNegative("amplitude", 0.6))),
        light_(p.color("light", Color(0.8f, 0.6f, 0.38f))),
        dark_(p.color("dark", Color(0.45f, 0.26f, 0.12f))) {}

  Color evaluate(const TextureQuery& q) const override {
    return blendColors(light_, dark_, evaluateScalar(q));
  }
  float evaluateScalar(const TextureQuery& q) const override {
    float w = space_.footprint(q);
    float a = noise::octaveWeight(rings_, w);
    if (a == 0) return 0.5f;
    Vec3f P = space_.point(q);
    float u = P[(axis_ + 1) % 3], v = P[(axis_ + 2) % 3];
    float ring = rings_ * std::sqrt(u * u + v * v);
    if (amplitude_ > 0) ring += amplitude_ * fractal_.turbulence(P, w);
    float t = ring - std::floor(ring);
    return 0.5f + a * (t - 0.5f);
  }
  Color maxValue() const override { return max(light_, dark_); }
  bool usesFootprint() const override { return true; }  // octaves fade under the footprint

 private:
  SolidSpace space_;
  Fractal fractal_;
  int axis_;
  float rings_, amplitude_;
  Color light_, dark_;
};

}  // namespace

LANCER_REGISTER_TYPE(Texture, "wood", [](const Params& p, BuildContext&) -> std::unique_ptr<Texture> {
  return std::make_unique<WoodTexture>(p);
});

}  // namespace lancer::textures
