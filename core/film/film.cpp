#include "core/film/film.h"

#include <cmath>

namespace lancer {

Vec2f sampleFilter(PixelFilter filter, SampleStream& samples) {
  Vec2f u = samples.next2D();
  if (filter == PixelFilter::Box) return {u.x - 0.5f, u.y - 0.5f};
  // Box-Muller, redrawn when outside the 2-pixel support (a 4-sigma event, p ~ 1e-4).
  constexpr float sigma = 0.5f, radius = 2.0f;
  for (int attempt = 0;; ++attempt) {
    float r = sigma * std::sqrt(-2 * std::log(1 - u.x));
    float phi = 2 * kPi * u.y;
    Vec2f d{r * std::cos(phi), r * std::sin(phi)};
    if ((std::abs(d.x) <= radius && std::abs(d.y) <= radius) || attempt == 8) {
      return {std::clamp(d.x, -radius, radius), std::clamp(d.y, -radius, radius)};
    }
    u = samples.next2D();
  }
}

Film::Film(int width, int height, bool trackVariance)
    : width_(width), height_(height), pixels_(size_t(width) * height),
      moments_(trackVariance ? size_t(width) * height : 0) {}

ImageChannels Film::resolve(int spp, const std::vector<std::string>& aovs) const {
  ImageChannels image;
  image.width = width_;
  image.height = height_;
  image.channelNames = {"R", "G", "B", "A"};
  // The AOVs' channels in the order the scene lists them.
  enum class Aov { Albedo, Normal, Depth, Variance };
  std::vector<Aov> order;
  for (const std::string& a : aovs) {
    if (a == "albedo") order.push_back(Aov::Albedo), image.channelNames.insert(image.channelNames.end(), {"albedo.R", "albedo.G", "albedo.B"});
    if (a == "normal") order.push_back(Aov::Normal), image.channelNames.insert(image.channelNames.end(), {"N.X", "N.Y", "N.Z"});
    if (a == "depth") order.push_back(Aov::Depth), image.channelNames.push_back("Z");
    if (a == "variance") order.push_back(Aov::Variance), image.channelNames.insert(image.channelNames.end(), {"variance.R", "variance.G", "variance.B"});
  }
  size_t nc = image.channelNames.size();
  image.pixels.resize(pixels_.size() * nc);
  float inv = spp > 0 ? 1.0f / float(spp) : 0.0f;
  for (size_t i = 0; i < pixels_.size(); ++i) {
    const Pixel& p = pixels_[i];
    float* out = &image.pixels[i * nc];
    int c = 0;
    for (int k = 0; k < 3; ++k) out[c++] = p.radiance[k] * inv;
    out[c++] = p.alpha * inv;
    for (Aov aov : order) {
      switch (aov) {
        case Aov::Albedo:
          for (int k = 0; k < 3; ++k) out[c++] = p.albedo[k] * inv;
          break;
        case Aov::Normal: {
          // The mean of unit normals, renormalised where the pixel saw a surface.
          float len = length(p.normal);
          for (int k = 0; k < 3; ++k) out[c++] = len > 0 ? p.normal[k] / len : 0.0f;
          break;
        }
        case Aov::Depth:
          out[c++] = p.depth * inv;
          break;
        case Aov::Variance: {
          Moments m = moments_.empty() ? Moments{} : moments_[i];
          float n = float(m.count);
          for (int k = 0; k < 3; ++k) out[c++] = m.count > 1 ? std::max(0.0f, m.m2[k]) / (n * (n - 1)) : 0.0f;
          break;
        }
      }
    }
  }
  return image;
}

}  // namespace lancer
