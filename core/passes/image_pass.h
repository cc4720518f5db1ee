// Image passes: work after the tiles that adds light into the image, for things drawn in
// image space rather than traced (light-emitting particles as points or streaks, after
// Reeves 1983: "each particle is a point light source; a pixel gains intensity when a
// particle covers it"). A part hands one to the BuildContext while it is built
// (BuildContext::addImagePass); render() runs them in that order after the last tile,
// inside its task arena, under its cancel, each timed as a phase of the report.
//
// A pass sees the camera (Camera::project maps a world point to the film) and, per pixel,
// what the tiles found: the fraction of the pixel's samples that hit a surface and their
// mean camera-space depth. ImageLayer::visibility turns that into a depth test against
// the surfaces in front: a point at depth z is seen through the whole pixel when it lies
// in front of the pixel's surface, and through its uncovered fraction when behind (at a
// silhouette, part of the pixel shows what is behind). What a pass adds is radiance on
// top of the pixel's value: not filtered, not in the variance AOV; a value that is not
// finite is dropped and counted with the render's non-finite samples.
#pragma once
#include <cstdint>
#include <string>

#include "core/math/vec.h"

namespace lancer {

class EffectsBuilder;
class PassContext;
struct Scene;

// What an image pass sees of the image: implemented over the film by the renderer
// (core/render/film_layer.h), so that a pass depends on no rendering code.
class ImageLayer {
 public:
  virtual ~ImageLayer() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  // The pixels rendered, [x0, y0, x1, y1) (the film's crop, or all of it).
  int x0() const { return window_[0]; }
  int y0() const { return window_[1]; }
  int x1() const { return window_[2]; }
  int y1() const { return window_[3]; }
  bool inside(int x, int y) const {
    return x >= window_[0] && y >= window_[1] && x < window_[2] && y < window_[3];
  }
  // The fraction of pixel (x, y)'s samples that hit a surface, in [0, 1].
  virtual float coverage(int x, int y) const = 0;
  // The mean camera-space depth of those samples; infinity when none hit.
  virtual float surfaceDepth(int x, int y) const = 0;
  // The fraction of pixel (x, y) through which a point at camera depth z is seen: 1 in
  // front of the pixel's surface (or where there is none), 1 - coverage behind it.
  float visibility(int x, int y, float z) const {
    return z <= surfaceDepth(x, y) ? 1.0f : 1.0f - coverage(x, y);
  }
  // Adds `radiance` to pixel (x, y)'s value; pixels outside the window and values that
  // are not finite are dropped (the latter counted).
  virtual void add(int x, int y, const Color& radiance) = 0;

 protected:
  explicit ImageLayer(const int window[4]) {
    for (int i = 0; i < 4; ++i) window_[i] = window[i];
  }

 private:
  int window_[4];
};

class ImagePass {
 public:
  virtual ~ImagePass() = default;
  // The effects this pass calls for (default: an entry "image_pass NAME" that runs).
  virtual void declareEffects(EffectsBuilder& b) const;
  // Adds into `image`; polls ctx.cancelled() and may return early when it is set.
  virtual void run(const Scene& scene, ImageLayer& image, PassContext& ctx) const = 0;

  std::string name;  // for the report: the part's JSON path ("media.fire")
  std::string type;  // the part's type ("particles")
};

}  // namespace lancer
