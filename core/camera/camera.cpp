#include "core/camera/camera.h"

#include "core/scene/params.h"

namespace lancer {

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
}

}  // namespace lancer
