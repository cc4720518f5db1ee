#include "plugins/radiosity/lightmap.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"

namespace lancer::radiosity {

Color LightMap::sample(const Chart& chart, float s, float t) const {
  // Continuous texel coordinates: texel i's centre is at i + 0.5.
  float x = chart.x + s * chart.width - 0.5f, y = chart.y + t * chart.height - 0.5f;
  int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  float fx = x - x0, fy = y - y0;
  auto texel = [&](int i, int j) {
    i = std::clamp(i, 0, width - 1);
    j = std::clamp(j, 0, height - 1);
    const float* p = &rgb[(size_t(j) * width + i) * 3];
    return Color(p[0], p[1], p[2]);
  };
  return (texel(x0, y0) * (1 - fx) + texel(x0 + 1, y0) * fx) * (1 - fy) +
         (texel(x0, y0 + 1) * (1 - fx) + texel(x0 + 1, y0 + 1) * fx) * fy;
}

int packCharts(std::vector<Chart>& charts, int padding, int atlasWidth) {
  std::vector<size_t> order(charts.size());
  std::iota(order.begin(), order.end(), size_t(0));
  // Tallest first (then widest, then index: deterministic), shelf by shelf.
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (charts[a].height != charts[b].height) return charts[a].height > charts[b].height;
    if (charts[a].width != charts[b].width) return charts[a].width > charts[b].width;
    return a < b;
  });
  int x = 0, y = 0, shelf = 0;
  for (size_t k : order) {
    Chart& c = charts[k];
    int w = c.width + 2 * padding, h = c.height + 2 * padding;
    if (x > 0 && x + w > atlasWidth) {
      y += shelf;
      x = shelf = 0;
    }
    c.x = x + padding;
    c.y = y + padding;
    x += w;
    shelf = std::max(shelf, h);
  }
  return y + shelf;
}

LightMap bakeLightMap(const std::vector<Chart>& charts, int width, int height,
                      const std::function<Color(size_t, float, float)>& radiosity) {
  LightMap map;
  map.width = width;
  map.height = height;
  // RGBA: alpha 1 marks the chart texels, 0 the gutters that push-pull fills.
  OIIO::ImageSpec spec(width, height, 4, OIIO::TypeDesc::FLOAT);
  spec.alpha_channel = 3;
  OIIO::ImageBuf atlas(spec);
  OIIO::ImageBufAlgo::zero(atlas);
  std::vector<float> pixels(size_t(width) * height * 4, 0.0f);
  for (size_t k = 0; k < charts.size(); ++k) {
    const Chart& c = charts[k];
    for (int j = 0; j < c.height; ++j)
      for (int i = 0; i < c.width; ++i) {
        Color v = radiosity(k, (i + 0.5f) / c.width, (j + 0.5f) / c.height);
        float* p = &pixels[(size_t(c.y + j) * width + (c.x + i)) * 4];
        p[0] = v.x, p[1] = v.y, p[2] = v.z, p[3] = 1;
      }
  }
  atlas.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, pixels.data());
  OIIO::ImageBuf filled;
  if (!OIIO::ImageBufAlgo::fillholes_pushpull(filled, atlas))
    throw Error("light map: OIIO could not fill the gutters: " + filled.geterror());
  filled.get_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, pixels.data());
  map.rgb.resize(size_t(width) * height * 3);
  for (size_t p = 0; p < size_t(width) * height; ++p)
    for (int ch = 0; ch < 3; ++ch) map.rgb[p * 3 + ch] = pixels[p * 4 + ch];
  return map;
}

void writeLightMap(const LightMap& map, const std::filesystem::path& path) {
  OIIO::ImageSpec spec(map.width, map.height, 3, OIIO::TypeDesc::HALF);
  spec.attribute("compression", "zip");
  spec.attribute("Software", "lancer radiosity bake");
  OIIO::ImageBuf buf(spec);
  buf.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, map.rgb.data());
  std::filesystem::path tmp = path;
  tmp += ".tmp.exr";
  if (!buf.write(tmp.string(), OIIO::TypeDesc::HALF, "openexr")) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw Error(path.string() + ": cannot write the light map: " + buf.geterror());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error(path.string() + ": cannot write the light map: " + ec.message());
}

}  // namespace lancer::radiosity
