// "orthographic": parallel rays along the view direction; height is the world-space
// height of the view, the width follows the image's aspect ratio.
#include <cmath>

#include "core/camera/camera.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"

namespace lancer {

namespace {

class OrthographicCamera final : public Camera {
 public:
  explicit OrthographicCamera(const Params& params) {
    readFrame(params);
    height_world_ = float(params.positive("height", 2.0));
  }

  bool isParallel() const override { return true; }

  // generateRay inverted; points behind the image plane are not seen.
  bool project(const Vec3f& p, Vec2f& film, float& pixelsPerUnit) const override {
    Vec3f v = p - position_;
    if (!(dot(v, forward_) >= 0)) return false;
    float perUnit = float(height_) / height_world_;
    film = {0.5f * width_ + dot(v, right_) * perUnit, 0.5f * height_ - dot(v, up_) * perUnit};
    pixelsPerUnit = perUnit;
    return std::isfinite(film.x) && std::isfinite(film.y);
  }

  Ray generateRay(Vec2f film, Vec2f) const override {
    float pixel = height_world_ / float(height_);
    float x = (film.x - 0.5f * width_) * pixel;
    float y = (0.5f * height_ - film.y) * pixel;
    Ray ray;
    ray.origin = position_ + right_ * x + up_ * y;
    ray.direction = forward_;
    ray.mask = kCameraRayMask;
    return ray;
  }

 private:
  float height_world_ = 2;
};

}  // namespace

LANCER_REGISTER_TYPE(Camera, "orthographic",
                     [](const Params& p, BuildContext&) -> std::unique_ptr<Camera> {
                       return std::make_unique<OrthographicCamera>(p);
                     });

}  // namespace lancer
