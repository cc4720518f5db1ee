#include "core/render/film_layer.h"

#include <algorithm>
#include <limits>

namespace lancer {

float FilmLayer::coverage(int x, int y) const {
  return std::clamp(film_.alphaSum(x, y) / float(spp_), 0.0f, 1.0f);
}

float FilmLayer::surfaceDepth(int x, int y) const {
  float hits = film_.alphaSum(x, y);
  return hits > 0 ? film_.depthSum(x, y) / hits : std::numeric_limits<float>::infinity();
}

void FilmLayer::add(int x, int y, const Color& radiance) {
  if (!inside(x, y)) return;
  if (!isFinite(radiance)) {
    ++nonFinite_;
    return;
  }
  film_.addRadianceSum(x, y, radiance * float(spp_));  // the film divides its sums by spp
}

}  // namespace lancer
