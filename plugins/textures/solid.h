// What the solid textures (noise, fbm, turbulence, marble, wood, regular) share: the map
// from a texture query into texture space with the footprint width there, the fractal
// keys, and colour ramps. See docs/textures.md "Solid textures".
//
// Keys read by SolidSpace:
//   "space": "object" (default) | "world"   object space follows the object (seed 3.6.4)
//   "scale": 1                              frequency multiplier: texture point = scale * T^-1(p)
//   "transform": [steps]                    optional, places the pattern (T) in that space,
//                                           the same steps as an object's transform
// Keys read by Fractal: "octaves" (6 unless the texture says, 1..16), "lacunarity" (2, > 1), "gain" (0.5, >
// 0).
#pragma once
#include <string>
#include <vector>

#include "core/math/transform.h"
#include "core/textures/texture.h"

namespace lancer::textures {

class SolidSpace {
 public:
  explicit SolidSpace(const Params& p);
  // The query point in texture space.
  Vec3f point(const TextureQuery& q) const;
  // The width w of the pixel footprint in texture space: max(|L dpdx|, |L dpdy|) with L the
  // linear map from world vectors to texture space (0 without a footprint).
  float footprint(const TextureQuery& q) const;

 private:
  bool object_ = true;
  float scale_ = 1;
  bool transformed_ = false;
  Transform inverse_;  // texture space from object (or world) space, scale included
  Vec3f vector(const TextureQuery& q, const Vec3f& worldVector) const;
};

struct Fractal {
  int octaves = 6;
  float lacunarity = 2, gain = 0.5f;
  float norm = 1;  // noise::amplitudeSum(octaves, gain)
  explicit Fractal(const Params& p, int defaultOctaves = 6);
  // turbulence / norm, in [0, 1].
  float turbulence(const Vec3f& p, float footprint) const;
  // fbm / norm, in [-1, 1].
  float fbm(const Vec3f& p, float footprint) const;
};

// A piecewise linear ramp through n >= 2 colours equally spaced over t in [0, 1].
class ColorRamp {
 public:
  ColorRamp() = default;
  explicit ColorRamp(std::vector<Color> stops) : stops_(std::move(stops)) {}
  Color operator()(float t) const;
  Color maxValue() const;

 private:
  std::vector<Color> stops_;
};

// Reads key as a list of 2 or more colours (each a non-negative number or a triple).
std::vector<Color> readColorList(const Params& p, const std::string& key, const std::vector<Color>& fallback);
// Reads "axis": "x" | "y" | "z" as 0, 1, 2.
int readAxis(const Params& p, const char* fallback);

inline Color blendColors(const Color& a, const Color& b, float t) {
  return a * (1 - t) + b * t;
}

// A solid texture whose colour blends two colours by its scalar t in [0, 1] (noise, fbm,
// turbulence, regular). Reads SolidSpace's keys, "color1" (default 0, at t = 0) and
// "color2" (default 1, at t = 1); subclasses give evaluateScalar().
class TwoColorSolid : public Texture {
 public:
  explicit TwoColorSolid(const Params& p);
  Color evaluate(const TextureQuery& q) const override {
    return blendColors(color1_, color2_, evaluateScalar(q));
  }
  Color maxValue() const override { return max(color1_, color2_); }

 protected:
  SolidSpace space_;

 private:
  Color color1_, color2_;
};

}  // namespace lancer::textures
