// Light maps: the patches' radiosity as one texture atlas. Each patch is a chart of
// width x height texels (its sides in the scene times the texel density), packed by rows
// ("shelves", tallest first) with `padding` texels of gutter around every chart. Texel
// (i, j) of a chart holds the radiosity at its centre, (s, t) = ((i + 0.5) / w, (j + 0.5) / h);
// the gutters are then filled from the charts by OIIO's push-pull hole filling, so that a
// bilinear lookup near a chart's edge reads the chart's own values rather than black.
#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/math/vec.h"

namespace lancer::radiosity {

struct Chart {
  int x = 0, y = 0;           // the atlas texel of its corner (s, t) = (0, 0)
  int width = 1, height = 1;  // texels, without the padding
};

struct LightMap {
  int width = 0, height = 0;
  std::vector<float> rgb;  // width * height * 3, row-major, row 0 at t = 0 of the charts there

  // Bilinear lookup at (s, t) of a chart (texel centres at half-integers).
  Color sample(const Chart& chart, float s, float t) const;
};

// Places the charts (their width and height given) into an atlas of the given width
// (charts wider than it widen it); returns the atlas height. Deterministic.
int packCharts(std::vector<Chart>& charts, int padding, int atlasWidth);

// Fills the atlas: every chart texel from radiance(chart index, s, t), then the gutters.
LightMap bakeLightMap(const std::vector<Chart>& charts, int width, int height,
                      const std::function<Color(size_t, float, float)>& radiosity);

// Writes the atlas as a half-float RGB EXR through OIIO; an Error naming path on failure.
void writeLightMap(const LightMap& map, const std::filesystem::path& path);

}  // namespace lancer::radiosity
