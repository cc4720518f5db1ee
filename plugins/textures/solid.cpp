#include "plugins/textures/solid.h"

#include <algorithm>
#include <cmath>

#include "core/geometry/shape.h"
#include "core/params/params.h"
#include "core/textures/noise.h"

namespace lancer::textures {

SolidSpace::SolidSpace(const Params& p) {
  object_ = p.choice("space", {"object", "world"}, "object") == "object";
  scale_ = float(p.positive("scale", 1.0));
  if (p.has("transform")) {
    Transform t = readTransform(p, "transform");
    if (t.determinant() == 0) p.fail("transform", "expected an invertible transform");
    transformed_ = !t.isIdentity();
    inverse_ = Transform::scale(Vec3d(scale_)) * t.inverse();
  }
}

Vec3f SolidSpace::point(const TextureQuery& q) const {
  const Vec3f& p = object_ ? q.objectP : q.p;
  return transformed_ ? inverse_.point(p) : p * scale_;
}

Vec3f SolidSpace::vector(const TextureQuery& q, const Vec3f& worldVector) const {
  Vec3f v = object_ ? q.objectVector(worldVector) : worldVector;
  return transformed_ ? inverse_.vector(v) : v * scale_;
}

float SolidSpace::footprint(const TextureQuery& q) const {
  if (!q.hasFootprint()) return 0;
  float w = std::max(length(vector(q, q.dpdx)), length(vector(q, q.dpdy)));
  return std::isfinite(w) ? w : 0.0f;
}

Fractal::Fractal(const Params& p, int defaultOctaves) {
  octaves = p.integer("octaves", defaultOctaves, 1);
  if (octaves > 16) p.fail("octaves", "expected at most 16 octaves, got " + std::to_string(octaves));
  double l = p.positive("lacunarity", 2.0);
  if (!(l > 1)) p.fail("lacunarity", "expected a lacunarity > 1, got " + describeJson(p.raw("lacunarity")));
  lacunarity = float(l);
  gain = float(p.positive("gain", 0.5));
  norm = noise::amplitudeSum(octaves, gain);
}

float Fractal::turbulence(const Vec3f& p, float footprint) const {
  return std::min(noise::turbulence(p, octaves, lacunarity, gain, footprint) / norm, 1.0f);
}

float Fractal::fbm(const Vec3f& p, float footprint) const {
  return std::clamp(noise::fbm(p, octaves, lacunarity, gain, footprint) / norm, -1.0f, 1.0f);
}

Color ColorRamp::operator()(float t) const {
  float x = std::clamp(t, 0.0f, 1.0f) * float(stops_.size() - 1);
  size_t i = std::min(size_t(x), stops_.size() - 2);
  return blendColors(stops_[i], stops_[i + 1], x - float(i));
}

Color ColorRamp::maxValue() const {
  Color m(0.f);
  for (const Color& c : stops_) m = max(m, c);
  return m;
}

std::vector<Color> readColorList(const Params& p, const std::string& key,
                                 const std::vector<Color>& fallback) {
  if (!p.has(key)) return fallback;
  const Json& v = p.raw(key);
  if (!v.is_array() || v.size() < 2)
    p.fail(key, "expected a list of 2 or more colours, got " + describeJson(v));
  auto component = [](const Json& x) {
    return x.is_number() && std::isfinite(x.get<double>()) && x.get<double>() >= 0;
  };
  std::vector<Color> colors;
  for (size_t i = 0; i < v.size(); ++i) {
    const Json& e = v[i];
    if (component(e)) {
      colors.emplace_back(float(e.get<double>()));
    } else if (e.is_array() && e.size() == 3 && component(e[0]) && component(e[1]) && component(e[2])) {
      colors.emplace_back(float(e[0].get<double>()), float(e[1].get<double>()), float(e[2].get<double>()));
    } else {
      // Named by its own JSON path ("textures.m.colors[1]: ..."), as color() would.
      static const Json kEmpty = Json::object();
      Params(kEmpty, p.file(), p.path())
          .fail(key + "[" + std::to_string(i) + "]",
                "expected a non-negative number or a triple of them, got " + describeJson(e));
    }
  }
  return colors;
}

int readAxis(const Params& p, const char* fallback) {
  std::string a = p.choice("axis", {"x", "y", "z"}, fallback);
  return a[0] - 'x';
}

TwoColorSolid::TwoColorSolid(const Params& p)
    : space_(p), color1_(p.color("color1", Color(0.f))), color2_(p.color("color2", Color(1.f))) {}

}  // namespace lancer::textures
