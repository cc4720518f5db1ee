// "perspective": a pinhole, or a thin lens when aperture (the lens radius) > 0,
// focused on the plane at focus_distance along the view direction.
// fov is the full angle across the image's smaller dimension. project() maps a point
// back to the film through the lens centre.
#include <cmath>

#include "core/camera/camera.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/sampling/sample_stream.h"

namespace lancer {

namespace {

class PerspectiveCamera final : public Camera {
 public:
  explicit PerspectiveCamera(const Params& params) {
    readFrame(params);
    double fov = params.positive("fov", 40.0);
    if (fov >= 180) params.fail("fov", "expected a field of view below 180 degrees, got " + describeJson(params.raw("fov")));
    tanHalfFov_ = float(std::tan(fov * M_PI / 360.0));
    aperture_ = float(params.nonNegative("aperture", 0.0));
    Vec3f lookAt = params.vec3("look_at", position_ + Vec3f(0, 0, -1));
    focusDistance_ = float(params.positive("focus_distance", length(lookAt - position_)));
  }

  Ray generateRay(Vec2f film, Vec2f lens) const override {
    float s = float(std::min(width_, height_));
    float x = (2 * film.x - width_) / s * tanHalfFov_;
    float y = (height_ - 2 * film.y) / s * tanHalfFov_;
    Vec3f d = forward_ + right_ * x + up_ * y;  // forward component 1
    Ray ray;
    ray.origin = position_;
    if (aperture_ > 0) {
      Vec3f focus = position_ + d * focusDistance_;
      Vec2f disk = concentricDisk(lens);
      ray.origin = position_ + (right_ * disk.x + up_ * disk.y) * aperture_;
      d = focus - ray.origin;
    }
    ray.direction = normalize(d);
    ray.mask = kCameraRayMask;
    return ray;
  }

  bool hasLens() const override { return aperture_ > 0; }

  // generateRay inverted: d = forward + right x + up y at unit depth.
  bool project(const Vec3f& p, Vec2f& film, float& pixelsPerUnit) const override {
    Vec3f v = p - position_;
    float z = dot(v, forward_);
    if (!(z > 0)) return false;
    float s = float(std::min(width_, height_));
    float scale = s / (2 * tanHalfFov_ * z);  // pixels per unit at depth z
    film = {0.5f * width_ + dot(v, right_) * scale, 0.5f * height_ - dot(v, up_) * scale};
    pixelsPerUnit = scale;
    return std::isfinite(film.x) && std::isfinite(film.y);
  }

 private:
  float tanHalfFov_ = 1, aperture_ = 0, focusDistance_ = 1;
};

}  // namespace

LANCER_REGISTER_TYPE(Camera, "perspective",
                     [](const Params& p, BuildContext&) -> std::unique_ptr<Camera> {
                       return std::make_unique<PerspectiveCamera>(p);
                     });

}  // namespace lancer
