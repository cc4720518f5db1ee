// The ImageLayer (core/passes/image_pass.h) that render() hands its image passes: the
// film after the tiles, with each pixel's coverage and mean depth from its sums.
#pragma once
#include <cstdint>

#include "core/film/film.h"
#include "core/passes/image_pass.h"

namespace lancer {

class FilmLayer final : public ImageLayer {
 public:
  // spp: the samples each pixel's sums hold; window: [x0, y0, x1, y1).
  FilmLayer(Film& film, int spp, const int window[4]) : ImageLayer(window), film_(film), spp_(spp) {}
  int width() const override { return film_.width(); }
  int height() const override { return film_.height(); }
  float coverage(int x, int y) const override;
  float surfaceDepth(int x, int y) const override;
  void add(int x, int y, const Color& radiance) override;
  uint64_t nonFinite() const { return nonFinite_; }

 private:
  Film& film_;
  int spp_;
  uint64_t nonFinite_ = 0;
};

}  // namespace lancer
