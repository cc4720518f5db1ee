// The seed's rendering of fire and fireworks (3.7.2.3): each particle a light-emitting
// point whose light is added into the pixels it covers, after the tiles (an image pass,
// core/passes/image_pass.h), with a depth test against the surfaces in front.
//
// A particle is a disc of radius `size` facing the camera, of radiance
// L = colour (1 - transparency). Projected, it has radius r = size * pixelsPerUnit pixels
// and carries the flux F = pi r^2 L (radiance times pixel area): what a traced emitting
// disc would put into the image. It is spread over the pixels near its centre with the
// weights w_i = clamp(r' + 1/2 - d_i, 0, 1) (d_i the distance from pixel i's centre,
// r' = max(r, 0.75) so that a point smaller than a pixel still covers a few), normalised to
// sum to 1: pixel i gains F w_i / sum w times the fraction of pixel i through which the
// particle's depth is seen (ImageLayer::visibility). Particles add; none hides another
// (fire and sparks are emitters, Reeves' own simplification).
//
// Streaks (Reeves drew them so): with camera.shutter = [open, close] and close > open, a
// particle moves from p + open v to p + close v during the shutter (the simulation's
// motion is exactly linear within a frame), and its flux is spread evenly along that path:
// N = ceil(length in pixels) + 1 points, each with F / N and its own depth. A streak
// carries the same light as the point, as the time average of a moving disc does.
#pragma once
#include <memory>

#include "core/passes/image_pass.h"
#include "plugins/volumes/particle_system.h"

namespace lancer {
class Camera;
}

namespace lancer::particles {

struct SplatStats {
  int64_t drawn = 0, behind = 0, outside = 0;  // particles
};

// Adds `frame`'s particles into `image` as seen by `camera` (streaks when its shutter is
// open for a while); `brightness` multiplies every particle's radiance. Stops early when
// ctx (if given) is cancelled.
SplatStats splatParticles(const Frame& frame, const Camera& camera, float brightness, ImageLayer& image,
                          const PassContext* ctx = nullptr);

class PointsPass final : public ImagePass {
 public:
  PointsPass(std::shared_ptr<const Frame> frame, float brightness)
      : frame_(std::move(frame)), brightness_(brightness) {}
  void run(const Scene& scene, ImageLayer& image, PassContext& ctx) const override;

 private:
  std::shared_ptr<const Frame> frame_;
  float brightness_;
};

}  // namespace lancer::particles
