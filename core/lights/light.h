// Lights, in the physical units of the scene contract (SCENE_FORMAT.md):
// the contribution of one light sample to the radiance leaving a surface is
//   brdf(wo, wi) * sample.value * cos(theta)   (theta between the shading normal and wi),
// where value is I / r^2 for a point light, E for a directional light, and
// L_e cos(theta_light) A / r^2 for a point sampled uniformly on an area light.
#pragma once
#include <limits>
#include <memory>
#include <string>

#include "core/lights/shadow_method.h"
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

// Where a light sits and which way it shines, for methods that render the scene from
// the light (shadow maps): a point light, a spot (its cone: axis and cos of its cutoff
// angle) or a directional light (direction is the way the light travels). Lights with
// a surface or at infinity in every direction (area, environment, ambient) are None.
struct LightProjection {
  enum class Kind { None, Point, Spot, Directional } kind = Kind::None;
  Vec3f position;
  Vec3f direction;  // Spot: unit axis; Directional: unit, the way the light travels
  float cosCutoff = -1;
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
  // The light's position and cone for shadow maps (None by default).
  virtual LightProjection projection() const { return {}; }

  bool shadows = true;
  // `shadow_method` (core/lights/shadow_method.h): null for `ray`, the traced default.
  std::unique_ptr<ShadowMethod> shadowMethod;
  std::string name;
  std::string type;

 protected:
  void readCommon(const Params& params);
};

}  // namespace lancer
