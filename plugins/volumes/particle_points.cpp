#include "plugins/volumes/particle_points.h"

#include <cmath>

#include "core/camera/camera.h"
#include "core/passes/pass.h"
#include "core/scene/scene.h"

namespace lancer::particles {

namespace {

constexpr float kMinRadius = 0.75f;  // pixels: the smallest footprint of a point
// Beyond this radius the weights' sum is taken as the disc's area instead of summed over
// pixels that may lie far off the image (the two agree within 1% there).
constexpr float kAnalyticRadius = 16.0f;
// Pixels between the points of a streak: below the smallest footprint's width (1.5 px).
constexpr float kStreakSpacing = 1.0f;

// Spreads `flux` (radiance x pixel area) over the pixels near film position c, at depth z:
// each pixel gets the share of its weight (the disc's coverage of it, a one-pixel ramp at
// the edge) in the weights' sum. The sum runs over every pixel the disc touches, on the
// image or not, or is the disc's area for large discs.
void splatPoint(Vec2f c, float radius, float z, const Color& flux, ImageLayer& image) {
  float r = std::max(radius, kMinRadius);
  float reach = r + 0.5f;
  int px0 = int(std::floor(c.x - reach)), px1 = int(std::floor(c.x + reach));
  int py0 = int(std::floor(c.y - reach)), py1 = int(std::floor(c.y + reach));
  auto weight = [&](int x, int y) {
    float dx = float(x) + 0.5f - c.x, dy = float(y) + 0.5f - c.y;
    return std::clamp(reach - std::sqrt(dx * dx + dy * dy), 0.0f, 1.0f);
  };
  double sum = 0;
  if (r >= kAnalyticRadius) {
    sum = kPi * double(r) * r;
  } else {
    for (int y = py0; y <= py1; ++y)
      for (int x = px0; x <= px1; ++x) sum += weight(x, y);
  }
  if (!(sum > 0)) return;
  Color perWeight = flux * float(1 / sum);
  for (int y = std::max(py0, image.y0()); y <= std::min(py1, image.y1() - 1); ++y)
    for (int x = std::max(px0, image.x0()); x <= std::min(px1, image.x1() - 1); ++x)
      if (float w = weight(x, y); w > 0) image.add(x, y, perWeight * (w * image.visibility(x, y, z)));
}

}  // namespace

SplatStats splatParticles(const Frame& frame, const Camera& camera, float brightness, ImageLayer& image,
                          const PassContext* ctx) {
  SplatStats stats;
  const float open = camera.shutterOpen(), close = camera.shutterClose();
  const bool streaks = close > open;
  const float margin = 4;  // pixels: a point just off the image still reaches into it
  // Whether the film box [lo, hi] grown by `reach` pixels misses the image.
  auto offImage = [&](Vec2f lo, Vec2f hi, float reach) {
    return hi.x + reach < float(image.x0()) || hi.y + reach < float(image.y0()) ||
           lo.x - reach > float(image.x1()) || lo.y - reach > float(image.y1());
  };
  for (size_t i = 0; i < frame.particles.size(); ++i) {
    if (ctx && i % 8192 == 0 && ctx->cancelled()) break;
    const Particle& p = frame.particles[i];
    Color radiance = p.color * (p.opacity() * brightness);
    if (isBlack(radiance) || !(p.size > 0)) continue;
    if (!streaks) {
      Vec2f f;
      float perUnit;
      if (!camera.project(p.position, f, perUnit)) {
        ++stats.behind;
        continue;
      }
      float r = p.size * perUnit;
      if (offImage(f, f, r + margin)) {
        ++stats.outside;
        continue;
      }
      splatPoint(f, r, camera.depth(p.position), radiance * float(kPi * r * r), image);
      ++stats.drawn;
      continue;
    }
    // A streak: the path during the shutter, in N points of F / N each.
    Vec3f a = p.position + p.velocity * open, b = p.position + p.velocity * close;
    Vec2f fa, fb;
    float ua, ub;
    if (!camera.project(a, fa, ua) || !camera.project(b, fb, ub)) {
      ++stats.behind;
      continue;
    }
    float length = std::hypot(fb.x - fa.x, fb.y - fa.y);
    float reach = p.size * std::max(ua, ub) + margin;
    if (offImage({std::min(fa.x, fb.x), std::min(fa.y, fb.y)}, {std::max(fa.x, fb.x), std::max(fa.y, fb.y)},
                 reach)) {
      ++stats.outside;
      continue;
    }
    int n = int(std::min(4096.0f, std::ceil(length / kStreakSpacing))) + 1;
    // The point's flux at the frame's instant, spread along the path.
    Vec2f f0;
    float u0;
    float r0 = camera.project(p.position, f0, u0) ? p.size * u0 : p.size * 0.5f * (ua + ub);
    Color share = radiance * float(kPi * r0 * r0 / n);
    for (int j = 0; j < n; ++j) {
      float s = open + (close - open) * (float(j) + 0.5f) / float(n);
      Vec3f q = p.position + p.velocity * s;
      Vec2f f;
      float perUnit;
      if (!camera.project(q, f, perUnit)) continue;
      splatPoint(f, p.size * perUnit, camera.depth(q), share, image);
    }
    ++stats.drawn;
  }
  return stats;
}

void PointsPass::run(const Scene& scene, ImageLayer& image, PassContext& ctx) const {
  ctx.setTotal(1);
  splatParticles(*frame_, *scene.camera, brightness_, image, &ctx);
  ctx.advance();
}

}  // namespace lancer::particles
