// "environment": light arriving from infinitely far away, from every direction.
//   {"type": "environment", "file": "sky.exr", "scale": 1, "rotate": 0}   (lat-long image)
//   {"type": "environment", "radiance": [0.5, 0.6, 0.8]}                  (constant)
// The image is lat-long with +y up: row 0 is +y, u = 0 at -z, increasing towards +x
// (u = atan2(x, -z) / 2 pi, v = acos(y) / pi: the same convention as Mitsuba 3's envmap),
// looked up by nearest texel. `rotate` turns the environment about +y by that many degrees
// (right-handed); `scale` multiplies the radiance.
//
// Under path it is a light sampled by next-event estimation, by a piecewise-constant
// distribution over texels proportional to luminance * sin(theta) (uniform over the sphere
// when constant), and seen by every ray that leaves the scene. Under whitted it lights only
// the rays that leave the scene (it replaces `background`); it is never a direct light
// there, so sample() returns false and the path integrator calls sampleDirection().
#pragma once
#include <memory>
#include <vector>

#include "core/lights/light.h"
#include "core/sampling/distribution.h"

namespace lancer {

class EnvironmentLight final : public Light {
 public:
  // A constant environment of this radiance.
  explicit EnvironmentLight(const Color& radiance);
  // A lat-long image (width x height RGB, row-major from the top row), times scale,
  // turned by rotateDegrees about +y (any finite angle: it is reduced modulo 360 in double).
  EnvironmentLight(std::vector<Color> texels, int width, int height, float scale, double rotateDegrees);

  bool sample(const Vec3f&, SampleStream&, LightSample&) const override { return false; }
  bool isEnvironment() const override { return true; }

  // The radiance arriving along -direction, i.e. seen looking towards `direction` (unit, world).
  Color eval(const Vec3f& direction) const;
  // A direction towards the environment, its radiance divided by its density (solid angle)
  // and that density. False when the environment is black.
  bool sampleDirection(Vec2f u, Vec3f& direction, Color& radianceOverPdf, float& pdf) const;
  float pdf(const Vec3f& direction) const;
  bool isBlack() const { return black_; }
  bool isConstant() const { return texels_.empty(); }

  // The direction of texel coordinates (u, v) in [0,1]^2 and back (world space).
  Vec3f direction(Vec2f uv) const;
  Vec2f uv(const Vec3f& direction) const;

 private:
  Color constant_;
  std::vector<Color> texels_;
  int width_ = 0, height_ = 0;
  float cosRot_ = 1, sinRot_ = 0;
  Distribution2D distribution_;
  bool black_ = false;
};

// The environment lights of a scene's light list (none: the background applies).
std::vector<const EnvironmentLight*> environmentLights(const std::vector<std::unique_ptr<Light>>& lights);

}  // namespace lancer
