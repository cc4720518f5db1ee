// Area lights: a shape emitting constant radiance from the side of its geometric
// normal (both sides when two_sided). Sampled uniformly by area:
//   value = L_e cos(theta_light) A / r^2   (the estimator of the irradiance integral).
// Made by an "area" entry of "lights" (with its own visible shape) and, by the scene
// builder, for every object whose material has an emission.
#pragma once
#include "core/geometry/shape.h"
#include "core/lights/light.h"

namespace lancer {

class AreaLight final : public Light {
 public:
  AreaLight(const Shape* shape, const Color& radiance, bool twoSided, int samples);
  bool sample(const Vec3f& p, SampleStream& samples, LightSample& out) const override;
  int sampleCount() const override { return samples_; }
  bool isArea() const override { return true; }
  const Shape* shape() const { return shape_; }  // the emitting surface (path: MIS of hits on it)

 private:
  const Shape* shape_;
  Color radiance_;
  bool twoSided_;
  int samples_;
};

}  // namespace lancer
