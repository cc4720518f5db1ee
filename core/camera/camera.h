// Cameras: a frame (position, forward, right, up) and a map from film positions to rays.
#pragma once
#include "core/geometry/ray.h"

namespace lancer {

class Params;
class EffectsBuilder;

class Camera {
 public:
  virtual ~Camera() = default;
  // Called once the film's resolution is known.
  void setResolution(int width, int height) {
    width_ = width;
    height_ = height;
  }
  // filmPos in pixels, (0,0) at the top-left corner of the image; lens in [0,1)^2.
  virtual Ray generateRay(Vec2f filmPos, Vec2f lens) const = 0;
  // The rays through the film positions one pixel right and one pixel down, with the
  // same lens sample, moved towards the centre ray by `scale` (the footprint of one of
  // several samples in a pixel is narrower than the pixel). Works for every camera.
  RayDifferential generateDifferential(Vec2f filmPos, Vec2f lens, const Ray& centre, float scale) const;
  virtual bool hasLens() const { return false; }
  // The effects the camera calls for (depth of field when it has a lens).
  virtual void declareEffects(EffectsBuilder& b) const;
  // True when all camera rays are parallel (the eye is at infinity).
  virtual bool isParallel() const { return false; }
  // Camera-space depth of a world point (distance along the view direction).
  float depth(const Vec3f& p) const { return dot(p - position_, forward_); }
  // The film position (pixels, as generateRay takes them) of the world point p, and how
  // many pixels one scene unit at p spans across the view; false when p is not in front of
  // the camera, or the camera cannot project points (the default). A thin lens projects
  // through its centre (points stay in focus).
  virtual bool project(const Vec3f& p, Vec2f& film, float& pixelsPerUnit) const;
  // camera.shutter: the interval the shutter is open, in frames from the frame's instant
  // ([0, 0] by default: an instant). Only what is drawn after the tiles moves during it
  // (particles' streaks); traced surfaces are seen at the frame's instant.
  float shutterOpen() const { return shutterOpen_; }
  float shutterClose() const { return shutterClose_; }
  const Vec3f& position() const { return position_; }
  const Vec3f& forward() const { return forward_; }
  const Vec3f& right() const { return right_; }
  const Vec3f& up() const { return up_; }

 protected:
  // Reads position, look_at, up and shutter; up is made perpendicular to the view
  // direction and image right is direction x up.
  void readFrame(const Params& params);

  Vec3f position_, forward_{0, 0, -1}, right_{1, 0, 0}, up_{0, 1, 0};
  float shutterOpen_ = 0, shutterClose_ = 0;
  int width_ = 1, height_ = 1;
};

}  // namespace lancer
