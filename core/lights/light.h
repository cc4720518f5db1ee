// Lights, in the physical units of the scene contract (SCENE_FORMAT.md):
// the contribution of one light sample to the radiance leaving a surface is
//   brdf(wo, wi) * sample.value * cos(theta)   (theta between the shading normal and wi),
// where value is I / r^2 for a point light, E for a directional light, and
// L_e cos(theta_light) A / r^2 for a point sampled uniformly on an area light.
#pragma once
#include <limits>
#include <string>

#include "core/sampling/sample_stream.h"

namespace lancer {

class Params;
class EffectsBuilder;

struct LightSample {
  Vec3f wi;  // unit, from the shading point towards the light
  float distance = std::numeric_limits<float>::infinity();
  Color value;
  Vec3f pLight, pLightError, nLight;  // the sampled point (finite lights)
  bool atInfinity = false;
};

class Light {
 public:
  virtual ~Light() = default;
  // Samples the light as seen from p. Returns false when it contributes nothing there.
  virtual bool sample(const Vec3f& p, SampleStream& samples, LightSample& out) const = 0;
  // Lights with a surface need several samples for soft shadows; others exactly one.
  virtual int sampleCount() const { return 1; }
  virtual bool isArea() const { return false; }
  // The ambient light's kd-weighted term; zero for the others.
  virtual Color ambient() const { return Color(0.f); }
  virtual bool isAmbient() const { return false; }
  // Lights at infinity that only integrators with light sampling (next-event
  // estimation) sample; the others see them through the rays that leave the scene.
  virtual bool isEnvironment() const { return false; }
  // The effects this light calls for; label names it in the report ("lights[0] (point)").
  // Default: direct lighting (and, for area lights, their sampling).
  virtual void declareEffects(EffectsBuilder& b, const std::string& label) const;

  bool shadows = true;
  std::string name;
  std::string type;

 protected:
  void readCommon(const Params& params);
};

}  // namespace lancer
