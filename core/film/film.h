// Film: per-pixel sums of the camera samples and of the AOVs, and the running variance of
// the radiance (Welford), for the "variance" AOV. Each pixel is owned by
// one tile and so by one thread: no atomics. Filters gather: a pixel's samples are
// drawn from its own filter (filter importance sampling, every weight 1), so the
// result does not depend on tile boundaries or order.
#pragma once
#include <vector>

#include "core/image/image_io.h"
#include "core/integrators/integrator.h"
#include "core/sampling/sample_stream.h"

namespace lancer {

// The offset of a sample from the pixel centre, in pixels, drawn from the filter:
// box: uniform over the pixel; gaussian: sigma 0.5 px, truncated to radius 2 px.
Vec2f sampleFilter(PixelFilter filter, SampleStream& samples);

class Film {
 public:
  // trackVariance: keep the running variance of each pixel (the "variance" AOV). Off, the
  // film is 44 bytes a pixel instead of 72, which matters for allocation and cache misses.
  Film(int width, int height, bool trackVariance);
  void add(int x, int y, const CameraSample& sample);  // inline below: once per sample
  // The averaged image: R,G,B,A then the AOVs asked for (albedo.R/G/B, N.X/Y/Z, Z,
  // variance.R/G/B). "variance" is the estimated variance of the pixel's mean, per channel:
  // s^2 / n with s^2 the unbiased sample variance of its n radiance samples (0 when n < 2);
  // its square root is the standard error of the pixel. Zero unless the film tracks variance.
  ImageChannels resolve(int spp, const std::vector<std::string>& aovs) const;
  int width() const { return width_; }
  int height() const { return height_; }
  // After the tiles, for image passes (core/passes/image_pass.h): pixel (x, y)'s sums of
  // coverage and of camera-space depth over its samples, and a radiance sum added on top
  // (the variance moments stay those of the samples).
  float alphaSum(int x, int y) const { return pixels_[size_t(y) * width_ + x].alpha; }
  float depthSum(int x, int y) const { return pixels_[size_t(y) * width_ + x].depth; }
  void addRadianceSum(int x, int y, const Color& sum) { pixels_[size_t(y) * width_ + x].radiance += sum; }

 private:
  struct Pixel {
    Color radiance, albedo;
    Vec3f normal;
    float alpha = 0, depth = 0;
  };
  struct Moments {
    Color mean, m2;  // Welford's running mean and sum of squared deviations of radiance
    uint32_t count = 0;
  };
  int width_, height_;
  std::vector<Pixel> pixels_;
  std::vector<Moments> moments_;  // empty unless the film tracks variance
};

inline void Film::add(int x, int y, const CameraSample& s) {
  size_t index = size_t(y) * width_ + x;
  Pixel& p = pixels_[index];
  p.radiance += s.radiance;
  p.albedo += s.albedo;
  p.normal += s.normal;
  p.alpha += s.alpha;
  p.depth += s.depth;
  if (moments_.empty()) return;
  Moments& m = moments_[index];
  ++m.count;
  Color delta = s.radiance - m.mean;
  m.mean += delta / float(m.count);
  m.m2 += delta * (s.radiance - m.mean);
}

}  // namespace lancer
