#include "core/camera/camera.h"

#include <vector>

#include "core/effects/effects.h"
#include "core/params/params.h"

namespace lancer {

void Camera::declareEffects(EffectsBuilder& b) const {
  if (hasLens()) b.request("depth_of_field", "the camera has aperture > 0 (thin lens)");
}

void Camera::readFrame(const Params& params) {
  position_ = params.vec3("position", Vec3f(0, 0, 0));
  Vec3f lookAt = params.vec3("look_at", position_ + Vec3f(0, 0, -1));
  Vec3f up = params.vec3("up", Vec3f(0, 1, 0));
  Vec3f view = lookAt - position_;
  if (length(view) == 0) params.fail("look_at", "look_at equals position");
  forward_ = normalize(view);
  Vec3f right = cross(forward_, up);
  if (length(right) < 1e-6f * length(up)) params.fail("up", "up is parallel to the view direction");
  right_ = normalize(right);
  up_ = cross(right_, forward_);
  if (params.has("shutter")) {
    std::vector<double> shutter = params.numbers("shutter");
    if (shutter.size() != 2 || !(shutter[0] <= shutter[1]) || shutter[1] - shutter[0] > 1)
      params.fail("shutter",
                  "expected [open, close] in frames with open <= close and close - open <= 1, got " +
                      describeJson(params.raw("shutter")));
    shutterOpen_ = float(shutter[0]);
    shutterClose_ = float(shutter[1]);
  }
}

bool Camera::project(const Vec3f&, Vec2f&, float&) const {
  return false;
}

RayDifferential Camera::generateDifferential(Vec2f filmPos, Vec2f lens, const Ray& centre, float scale) const {
  RayDifferential d;
  Ray rx = generateRay({filmPos.x + 1, filmPos.y}, lens);
  Ray ry = generateRay({filmPos.x, filmPos.y + 1}, lens);
  Vec3f dir = normalize(centre.direction);
  d.xOrigin = centre.origin + (rx.origin - centre.origin) * scale;
  d.yOrigin = centre.origin + (ry.origin - centre.origin) * scale;
  d.xDirection = normalize(dir + (normalize(rx.direction) - dir) * scale);
  d.yDirection = normalize(dir + (normalize(ry.direction) - dir) * scale);
  d.valid = isFinite(d.xDirection) && isFinite(d.yDirection);
  return d;
}

}  // namespace lancer
