#include "plugins/hair/groom.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/geometry/triangle_mesh.h"
#include "core/params/params.h"
#include "core/plugin/build_context.h"
#include "core/sampling/distribution.h"
#include "core/sampling/sample_stream.h"
#include "core/sampling/warps.h"
#include "core/textures/texture.h"

namespace lancer::hair {

namespace {

// The defaults a style gives; wave and curl sizes are fractions of the length, their
// frequencies per length.
struct Style {
  double lean, deviation, droop, waveAmplitude, waveFrequency, curlRadius, curlTurns, lengthVariation,
      triangleVariation;
};

const std::map<std::string, Style>& styles() {
  static const std::map<std::string, Style> table = {
      //            lean  dev   droop waveA  waveF curlR  curlT lenVar triVar
      {"straight", {0.5, 3, 0.5, 0, 0, 0, 0, 0.1, 0.05}},  {"wavy", {0.5, 5, 0.5, 0.04, 4, 0, 0, 0.1, 0.05}},
      {"curly", {0.3, 10, 0.2, 0, 0, 0.05, 8, 0.15, 0.1}}, {"fur", {0.4, 15, 0.1, 0, 0, 0, 0, 0.2, 0.2}},
      {"beard", {0.6, 20, 0.3, 0, 0, 0.03, 3, 0.3, 0.3}},  {"moustache", {0.8, 8, 0.6, 0, 0, 0, 0, 0.2, 0.2}},
  };
  return table;
}

struct Growth {
  uint32_t segments = 16;
  double length = 0.1, lengthVariation = 0, triangleVariation = 0;
  Vec3d direction{0, -1, 0};
  double lean = 0.5, deviationCos = 1, droop = 0;
  double waveAmplitude = 0, waveFrequency = 0, curlRadius = 0, curlTurns = 0;
  Color color;
  double colorVariation = 0;
};

// A unit vector in the cap of directions within angle acos(cosMax) of axis, uniform.
Vec3d inCap(const Vec3d& axis, double cosMax, Vec2f u) {
  double z = 1 - double(u.x) * (1 - cosMax);
  double r = std::sqrt(std::max(0.0, 1 - z * z)), phi = 2 * M_PI * double(u.y);
  Frame f{Vec3f(axis)};
  return normalize(Vec3d(f.s) * (r * std::cos(phi)) + Vec3d(f.t) * (r * std::sin(phi)) + axis * z);
}

Vec3d unitPerpendicular(const Vec3d& g, float u) {
  Frame f{Vec3f(g)};
  double phi = 2 * M_PI * double(u);
  return Vec3d(f.s) * std::cos(phi) + Vec3d(f.t) * std::sin(phi);
}

}  // namespace

Strands growGroom(const Params& g, BuildContext& context, std::string* description) {
  // The surface: any object dict whose shape is a triangle mesh.
  std::unique_ptr<Shape> surface = context.create<Shape>(TypeCategory::Shape, g.object("surface"));
  const TriangleMesh* mesh = surface->triangleMesh();
  if (!mesh || mesh->triangleCount() == 0)
    g.fail("surface",
           "a groom grows on a triangle mesh (a 'mesh', 'quad' or 'box'), not on " + surface->describe());

  std::string styleName =
      g.choice("style", {"straight", "wavy", "curly", "fur", "beard", "moustache"}, "straight");
  const Style& style = styles().at(styleName);
  Growth grow;
  grow.length = g.positive("length", 0.1);
  grow.segments = uint32_t(g.integer("segments", 16, 1));
  if (grow.segments > 1024) g.fail("segments", "must be at most 1024, got " + std::to_string(grow.segments));
  grow.lean = g.number("lean", style.lean);
  if (!(grow.lean >= 0 && grow.lean <= 1))
    g.fail("lean", "expected a number in [0, 1], got " + std::to_string(grow.lean));
  if (g.has("direction")) {
    Vec3d d = g.vec3d("direction");
    if (!(length(d) > 0)) g.fail("direction", "must not be the zero vector");
    grow.direction = normalize(d);
  }
  double deviation = g.nonNegative("deviation", style.deviation);
  if (deviation > 180) g.fail("deviation", "must be at most 180 degrees, got " + std::to_string(deviation));
  grow.deviationCos = std::cos(deviation * M_PI / 180);
  grow.droop = g.nonNegative("droop", style.droop);
  grow.waveAmplitude = g.nonNegative("wave_amplitude", style.waveAmplitude * grow.length);
  grow.waveFrequency = g.nonNegative("wave_frequency", style.waveFrequency / grow.length);
  grow.curlRadius = g.nonNegative("curl_radius", style.curlRadius * grow.length);
  grow.curlTurns = g.nonNegative("curl_turns", style.curlTurns / grow.length);
  grow.lengthVariation = g.nonNegative("length_variation", style.lengthVariation);
  grow.triangleVariation = g.nonNegative("triangle_variation", style.triangleVariation);
  if (grow.lengthVariation >= 1) g.fail("length_variation", "must be below 1 (lengths stay positive)");
  if (grow.triangleVariation >= 1) g.fail("triangle_variation", "must be below 1 (lengths stay positive)");
  grow.color = g.color("color", Color(0.35f, 0.22f, 0.12f));
  grow.colorVariation = g.nonNegative("color_variation", 0.0);
  uint64_t seed = uint64_t(g.integer("seed", 0, 0));

  // Strands per triangle in proportion to area (times the density texture, if any).
  size_t triangles = mesh->triangleCount();
  std::vector<float> weights(triangles);
  double totalArea = 0;
  for (size_t t = 0; t < triangles; ++t) {
    const uint32_t* tri = mesh->triangle(uint32_t(t));
    Vec3f p0 = mesh->position(tri[0]), p1 = mesh->position(tri[1]), p2 = mesh->position(tri[2]);
    weights[t] = 0.5f * length(cross(p1 - p0, p2 - p0));
    totalArea += weights[t];
  }
  if (!(totalArea > 0)) g.fail("surface", "has no area to grow strands on");
  uint64_t count = 0;
  if (g.has("count") == g.has("density"))
    g.fail("count", "give either 'count' (strands) or 'density' (strands per unit area)");
  if (g.has("count")) {
    double n = g.positive("count");
    if (n != std::floor(n)) g.fail("count", "must be a whole number of strands");
    count = uint64_t(n);
  } else {
    count = uint64_t(std::llround(g.positive("density") * totalArea));
    if (count == 0)
      g.fail("density", "gives no strand on this surface (area " + std::to_string(totalArea) + ")");
  }
  constexpr uint64_t kMaxStrands = 50'000'000;
  if (count > kMaxStrands)
    g.fail(g.has("count") ? "count" : "density",
           "asks for " + std::to_string(count) + " strands (at most 50,000,000)");
  const Texture* density = nullptr;
  float densityMax = 1;
  if (g.has("density_texture")) {
    density = context.texture(g, "density_texture", g.string("density_texture"));
    densityMax = maxComponent(density->maxValue());
    if (!(densityMax > 0)) g.fail("density_texture", "is zero everywhere: no strand could grow");
  }
  g.finish();

  Strands s;
  uint64_t points = count * (grow.segments + 1);
  context.reserveMemory(g, "", points * (sizeof(Vec3f) + sizeof(Color)) + count * sizeof(uint32_t),
                        "a groom of " + std::to_string(count) + " strands");
  s.counts.assign(count, grow.segments + 1);
  s.points.resize(points);
  s.colors.resize(points);
  Distribution1D pick(weights.data(), weights.size());

  tbb::parallel_for(
      tbb::blocked_range<uint64_t>(0, count, 256), [&](const tbb::blocked_range<uint64_t>& range) {
        for (uint64_t k = range.begin(); k != range.end(); ++k) {
          SampleStream rng(seed, k, 0);
          // The root: a triangle by area, a point uniform in it; with a density texture, kept
          // with probability density / max (up to 64 tries, then the last point drawn).
          SurfaceHit root;
          size_t tri = 0;
          for (int attempt = 0; attempt < 64; ++attempt) {
            float pdf;
            pick.sampleContinuous(rng.next1D(), pdf, tri);
            Vec2f u = rng.next2D();
            float su = std::sqrt(u.x);
            RayHit rh;
            rh.primId = uint32_t(tri);
            rh.u = su * (1 - u.y);  // barycentric weights of vertices 1 and 2
            rh.v = su * u.y;
            Ray probe;
            root = mesh->surfaceHit(probe, rh);
            if (!density) break;
            TextureQuery q;
            q.p = root.p, q.objectP = root.objectP, q.uv = root.uv, q.n = root.ns, q.objectN = root.ns;
            if (rng.next1D() * densityMax < maxComponent(density->evaluate(q))) break;
          }
          SampleStream triangleRng(seed, tri, 1);
          float triangleLength = triangleRng.next1D(), triangleTurn = triangleRng.next1D();
          Vec2f triangleAxis = triangleRng.next2D();

          Vec3d n(root.ns);
          Vec3d g0 = normalize(n * (1 - grow.lean) + grow.direction * grow.lean);
          if (!(length(g0) > 0)) g0 = n;
          // The triangle's shared turn, then the strand's own deviation.
          double turn = grow.triangleVariation * (30.0 * M_PI / 180) * double(triangleTurn);
          g0 = normalize(g0 * std::cos(turn) + unitPerpendicular(g0, triangleAxis.x) * std::sin(turn));
          if (grow.deviationCos < 1) g0 = inCap(g0, grow.deviationCos, rng.next2D());
          double L = grow.length * (1 + grow.lengthVariation * (2 * double(rng.next1D()) - 1)) *
                     (1 + grow.triangleVariation * (2 * double(triangleLength) - 1));
          Vec3d a = unitPerpendicular(g0, rng.next1D()), b = cross(g0, a);
          double phase = 2 * M_PI * double(rng.next1D());
          float shade = float(1 + grow.colorVariation * (2 * double(rng.next1D()) - 1));
          Color color = grow.color * std::max(0.0f, shade);

          Vec3d centre(root.p), dir = g0;
          double step = L / grow.segments;
          Vec3f* out = &s.points[k * (grow.segments + 1)];
          Color* colors = &s.colors[k * (grow.segments + 1)];
          for (uint32_t i = 0; i <= grow.segments; ++i) {
            double arc = step * i, f = double(i) / grow.segments, rise = std::min(1.0, 4 * f);
            Vec3d offset = a * (grow.waveAmplitude * std::sin(2 * M_PI * grow.waveFrequency * arc + phase));
            if (grow.curlRadius > 0) {
              double angle = 2 * M_PI * grow.curlTurns * arc + phase;
              offset +=
                  (a * std::cos(angle) + b * std::sin(angle) - a * std::cos(phase) - b * std::sin(phase)) *
                  grow.curlRadius;
            }
            out[i] = Vec3f(centre + offset * rise);
            colors[i] = color;
            centre += dir * step;
            if (grow.droop > 0) {
              Vec3d bent = dir + grow.direction * (grow.droop / grow.segments);
              if (length(bent) > 0) dir = normalize(bent);
            }
          }
        }
      });
  if (description)
    *description =
        "groom '" + styleName + "' of " + std::to_string(count) + " strands on " + surface->describe();
  return s;
}

}  // namespace lancer::hair
