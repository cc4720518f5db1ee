// "point" and "spot": intensity I is radiant intensity, so the irradiance at distance r
// on a surface at angle theta is I cos(theta) / r^2. A spot multiplies by
// cos^concentration of the angle to its axis and is zero beyond cutoff (hard edge).
#include <cmath>

#include "core/lights/light.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"

namespace lancer {

namespace {

class PointLight : public Light {
 public:
  explicit PointLight(const Params& params) {
    readCommon(params);
    position_ = params.vec3("position");
    intensity_ = params.color("intensity");
  }

  bool sample(const Vec3f& p, SampleStream&, LightSample& out) const override {
    Vec3f d = position_ - p;
    float r2 = lengthSquared(d);
    if (r2 == 0) return false;
    float r = std::sqrt(r2);
    out.wi = d / r;
    out.distance = r;
    out.value = intensity_ * (falloff(-out.wi) / r2);
    out.pLight = position_;
    out.pLightError = Vec3f(0.f);
    out.nLight = -out.wi;
    return !isBlack(out.value);
  }
  LightProjection projection() const override {
    LightProjection p;
    p.kind = LightProjection::Kind::Point;
    p.position = position_;
    return p;
  }

 protected:
  virtual float falloff(const Vec3f&) const { return 1; }
  Vec3f position_;
  Color intensity_;
};

class SpotLight final : public PointLight {
 public:
  explicit SpotLight(const Params& params) : PointLight(params) {
    Vec3f d = params.vec3("direction");
    if (length(d) == 0) params.fail("direction", "the direction is zero");
    axis_ = normalize(d);
    concentration_ = float(params.nonNegative("concentration", 1.0));
    double cutoff = params.nonNegative("cutoff", 90.0);
    if (cutoff > 180) params.fail("cutoff", "expected an angle in [0, 180] degrees, got " + describeJson(params.raw("cutoff")));
    cosCutoff_ = float(std::cos(cutoff * M_PI / 180.0));
  }
  LightProjection projection() const override {
    LightProjection p;
    p.kind = LightProjection::Kind::Spot;
    p.position = position_;
    p.direction = axis_;
    p.cosCutoff = cosCutoff_;
    return p;
  }

 private:
  float falloff(const Vec3f& fromLight) const override {
    float c = dot(fromLight, axis_);
    if (c < cosCutoff_) return 0;
    return c > 0 ? std::pow(c, concentration_) : 0;
  }
  Vec3f axis_;
  float concentration_ = 1, cosCutoff_ = 0;
};

// "directional": direction is the way the light travels; intensity is the irradiance
// on a surface facing it.
class DirectionalLight final : public Light {
 public:
  explicit DirectionalLight(const Params& params) {
    readCommon(params);
    Vec3f d = params.vec3("direction");
    if (length(d) == 0) params.fail("direction", "the direction is zero");
    towardsLight_ = -normalize(d);
    irradiance_ = params.color("intensity");
  }
  bool sample(const Vec3f&, SampleStream&, LightSample& out) const override {
    out.wi = towardsLight_;
    out.value = irradiance_;
    out.atInfinity = true;
    return !isBlack(irradiance_);
  }
  LightProjection projection() const override {
    LightProjection p;
    p.kind = LightProjection::Kind::Directional;
    p.direction = -towardsLight_;
    return p;
  }

 private:
  Vec3f towardsLight_;
  Color irradiance_;
};

// "ambient": under whitted, kd * intensity, unshadowed.
class AmbientLight final : public Light {
 public:
  explicit AmbientLight(const Params& params) {
    readCommon(params);
    intensity_ = params.color("intensity");
  }
  bool sample(const Vec3f&, SampleStream&, LightSample&) const override { return false; }
  Color ambient() const override { return intensity_; }
  bool isAmbient() const override { return true; }

 private:
  Color intensity_;
};

template <typename T>
std::unique_ptr<Light> make(const Params& p, BuildContext&) {
  return std::make_unique<T>(p);
}

}  // namespace

LANCER_REGISTER_TYPE(Light, "point", make<PointLight>);
LANCER_REGISTER_TYPE(Light, "spot", make<SpotLight>);
LANCER_REGISTER_TYPE(Light, "directional", make<DirectionalLight>);
LANCER_REGISTER_TYPE(Light, "ambient", make<AmbientLight>);

}  // namespace lancer
