#include "plugins/volumes/particle_system.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <numeric>

#include "core/error.h"
#include "core/params/params.h"
#include "core/sampling/sample_stream.h"

namespace lancer::particles {

namespace {

// The random dimensions of one particle, each a RANDOM of its own.
enum Dimension : uint32_t {
  kLifetime = 0,
  kPosition1,
  kPosition2,
  kPosition3,
  kDirection1,
  kDirection2,
  kSpeed,
  kSize,
  kColor,
  kTransparency,
};
// The births of a frame use index ~0 (no particle has it).
constexpr uint64_t kCountIndex = ~uint64_t(0);

float sampleAttribute(const Attribute& a, double r) {
  return float(a.mean + r * a.variation);
}

// Uniform in [0, 1) from a RANDOM.
double unit(double r) {
  return std::min(0.5 * (r + 1), 0x1.fffffffffffffp-1);
}

Vec3f uniformSphere(double r1, double r2) {
  double z = r1;  // uniform in [-1, 1]: Archimedes
  double phi = kPi * (r2 + 1);
  double s = std::sqrt(std::max(0.0, 1 - z * z));
  return Vec3f(float(s * std::cos(phi)), float(s * std::sin(phi)), float(z));
}

// A direction uniform in solid angle in the cone of half-angle `degrees` about n.
Vec3f inCone(const Emitter& e, double r1, double r2) {
  double cosMax = std::cos(double(e.ejectionAngle) * kPi / 180);
  double cosTheta = 1 - unit(r1) * (1 - cosMax);
  double sinTheta = std::sqrt(std::max(0.0, 1 - cosTheta * cosTheta));
  double phi = kPi * (r2 + 1);
  return normalize(e.u * float(sinTheta * std::cos(phi)) + e.v * float(sinTheta * std::sin(phi)) +
                   e.normal * float(cosTheta));
}

Attribute readAttribute(const Params& parent, const std::string& key, Attribute fallback, bool rate,
                        bool nonNegativeMean) {
  if (!parent.has(key)) return fallback;
  Attribute a;
  if (parent.raw(key).is_number()) {
    a.mean = float(nonNegativeMean ? parent.nonNegative(key) : parent.number(key));
    return a;
  }
  Params p = parent.object(key);
  a.mean = float(nonNegativeMean ? p.nonNegative("mean") : p.number("mean"));
  a.variation = float(p.nonNegative("variation", 0.0));
  if (rate) a.rate = float(p.number("rate", 0.0));
  p.finish();
  return a;
}

ColorAttribute readColor(const Params& parent, const std::string& key) {
  ColorAttribute c;
  if (!parent.has(key)) return c;
  if (!parent.raw(key).is_object()) {
    c.mean = parent.color(key);
    return c;
  }
  Params p = parent.object(key);
  c.mean = p.color("mean");
  c.variation = p.color("variation", Color(0.f));
  c.rate = p.vec3("rate", Vec3f(0.f));
  p.finish();
  return c;
}

Emitter readEmitter(const Params& parent) {
  Emitter e;
  if (!parent.has("emitter"))
    parent.fail("emitter",
                "expected the generation shape, e.g. {\"shape\": \"sphere\", "
                "\"center\": [0, 1, 0], \"radius\": 0.1}");
  Params p = parent.object("emitter");
  std::string shape = p.choice("shape", {"sphere", "circle", "rectangle"}, "sphere");
  e.shape = shape == "sphere" ? EmitterShape::Sphere
                              : (shape == "circle" ? EmitterShape::Circle : EmitterShape::Rectangle);
  e.center = p.vec3("center", Vec3f(0.f));
  if (e.shape == EmitterShape::Rectangle) {
    std::vector<double> size = p.numbers("size");
    if (size.size() != 2 || !(size[0] >= 0 && size[1] >= 0))
      p.fail("size",
             "expected [width, height], two non-negative numbers, got " + describeJson(p.raw("size")));
    e.width = float(size[0]);
    e.height = float(size[1]);
  } else {
    e.radius = float(p.nonNegative("radius", 0.0));
  }
  if (e.shape != EmitterShape::Sphere) {
    Vec3f n = p.vec3("normal", Vec3f(0, 1, 0));
    if (!(length(n) > 0)) p.fail("normal", "expected a non-zero vector");
    e.normal = normalize(n);
    double angle = p.nonNegative("ejection_angle", 0.0);
    if (angle > 180)
      p.fail("ejection_angle", "expected degrees in [0, 180], got " + describeJson(p.raw("ejection_angle")));
    e.ejectionAngle = float(angle);
    orthonormalBasis(e.normal, e.u, e.v);
    if (e.shape == EmitterShape::Rectangle && p.has("u")) {
      Vec3f u = p.vec3("u");
      u = u - e.normal * dot(u, e.normal);
      if (!(length(u) > 1e-6f)) p.fail("u", "expected a direction not parallel to the normal");
      e.u = normalize(u);
      e.v = cross(e.normal, e.u);
    }
  }
  p.finish();
  return e;
}

Births readBirths(const Params& parent) {
  Births b;
  if (!parent.has("birth"))
    parent.fail("birth", "expected the births per frame, e.g. {\"mean\": 100, \"variation\": 20}");
  Params p = parent.object("birth");
  b.perScreenArea = p.boolean("per_screen_area", false);
  b.mean = p.nonNegative("mean");
  b.variation = p.nonNegative("variation", 0.0);
  b.rate = p.number("rate", 0.0);
  b.referenceFrame = p.integer("reference_frame", 0, 0);
  if (p.has("frames")) {
    std::vector<double> f = p.numbers("frames");
    if (f.size() != 2 || f[0] < 0 || f[1] < f[0] || f[0] != std::floor(f[0]) || f[1] != std::floor(f[1]) ||
        f[1] > 1e9)
      p.fail("frames", "expected [first, last], whole frame numbers with 0 <= first <= last, got " +
                           describeJson(p.raw("frames")));
    b.first = int(f[0]);
    b.last = int(f[1]);
  }
  p.finish();
  return b;
}

}  // namespace

float Emitter::boundingRadius() const {
  return shape == EmitterShape::Rectangle ? 0.5f * std::sqrt(width * width + height * height) : radius;
}

double random(uint64_t seed, int64_t frame, uint64_t index, uint32_t dimension) {
  uint64_t key = mix64(mix64(mix64(seed + 0x9e3779b97f4a7c15ULL) ^ uint64_t(frame)) ^ index);
  uint64_t bits = mix64(key ^ (uint64_t(dimension + 1) * 0x9e3779b97f4a7c15ULL));
  return double(bits >> 11) * 0x1p-52 - 1;  // 53 bits: [-1, 1)
}

Spec readSpec(const Params& p) {
  Spec s;
  s.seed = uint64_t(p.integer("seed", 0, 0));
  s.emitter = readEmitter(p);
  s.births = readBirths(p);
  s.speed = readAttribute(p, "speed", Attribute{}, false, true);
  s.size = readAttribute(p, "size", Attribute{0.01f, 0, 0}, true, true);
  s.transparency = readAttribute(p, "transparency", Attribute{}, true, true);
  if (s.transparency.mean > 1) p.fail("transparency", "expected a mean transparency in [0, 1]");
  if (!p.has("lifetime"))
    p.fail("lifetime", "expected the lifetime in frames, e.g. {\"mean\": 20, \"variation\": 5}");
  s.lifetime = readAttribute(p, "lifetime", Attribute{}, false, true);
  if (s.maxLifetime() > 1e6f) p.fail("lifetime", "expected at most 1e6 frames");
  s.color = readColor(p, "color");
  if (p.has("forces")) {
    Params f = p.object("forces");
    s.gravity = f.vec3("gravity", Vec3f(0.f));
    s.wind = f.vec3("wind", Vec3f(0.f));
    s.drag = float(f.nonNegative("drag", 0.0));
    if (s.drag > 1) f.fail("drag", "expected a fraction of the relative velocity per frame in [0, 1]");
    f.finish();
  }
  return s;
}

int64_t birthCount(const Spec& spec, int frame, double screenArea) {
  const Births& b = spec.births;
  if (frame < b.first || (b.last >= 0 && frame > b.last)) return 0;
  double mean = b.mean + b.rate * double(frame - b.referenceFrame);
  double n = mean + random(spec.seed, frame, kCountIndex, 0) * b.variation;
  if (b.perScreenArea) n *= screenArea;
  if (!(n > 0)) return 0;
  n = std::min(n, 1e12);
  return int64_t(std::floor(n + unit(random(spec.seed, frame, kCountIndex, 1))));
}

bool particleAt(const Spec& spec, int birthFrame, uint32_t index, int frame, Particle& out) {
  const uint64_t seed = spec.seed;
  auto r = [&](uint32_t d) { return random(seed, birthFrame, index, d); };
  const int age = frame - birthFrame;
  float lifetime = sampleAttribute(spec.lifetime, r(kLifetime)) - float(age);
  if (!(lifetime > 0) || age < 0) return false;

  const Emitter& e = spec.emitter;
  Vec3f position = e.center, direction;
  switch (e.shape) {
    case EmitterShape::Sphere: {
      direction = uniformSphere(r(kDirection1), r(kDirection2));
      position += direction * float(e.radius * std::cbrt(unit(r(kPosition1))));
      break;
    }
    case EmitterShape::Circle: {
      double radius = e.radius * std::sqrt(unit(r(kPosition1)));
      double phi = kPi * (r(kPosition2) + 1);
      position += (e.u * float(std::cos(phi)) + e.v * float(std::sin(phi))) * float(radius);
      direction = inCone(e, r(kDirection1), r(kDirection2));
      break;
    }
    case EmitterShape::Rectangle:
      position += e.u * float(0.5 * e.width * r(kPosition1)) + e.v * float(0.5 * e.height * r(kPosition2));
      direction = inCone(e, r(kDirection1), r(kDirection2));
      break;
  }
  Vec3f velocity = direction * std::max(0.0f, sampleAttribute(spec.speed, r(kSpeed)));
  float size = sampleAttribute(spec.size, r(kSize));
  double rc = r(kColor);
  Color color = spec.color.mean + spec.color.variation * float(rc);
  float transparency = sampleAttribute(spec.transparency, r(kTransparency));

  // The frames since birth, one explicit Euler step each (the header's equations).
  const Vec3f gravity = spec.gravity, wind = spec.wind;
  const float drag = spec.drag;
  for (int k = 0; k < age; ++k) {
    position += velocity;
    velocity += gravity + (wind - velocity) * drag;
  }
  out.position = position;
  out.velocity = velocity;
  out.size = std::max(0.0f, size + spec.size.rate * float(age));
  out.color = max(color + spec.color.rate * float(age), Color(0.f));
  out.transparency = std::clamp(transparency + spec.transparency.rate * float(age), 0.0f, 1.0f);
  out.lifetime = lifetime;
  out.birthFrame = birthFrame;
  out.index = index;
  return true;
}

BirthWindow birthWindow(const Spec& spec, int frame, double screenArea) {
  BirthWindow w;
  w.frame = frame;
  // Born at g and alive at f: f - g < L <= the largest lifetime.
  int64_t first =
      std::max<int64_t>({0, spec.births.first, int64_t(frame) - int64_t(std::ceil(spec.maxLifetime()))});
  w.first = int(first);
  for (int64_t g = first; g <= frame; ++g) {
    w.counts.push_back(birthCount(spec, int(g), screenArea));
    w.chunkFirst.push_back(int64_t(w.chunkLiving.size()));
    w.births += w.counts.back();
    if (w.births > int64_t(1) << 32)
      throw Error("more than 2^32 particles born in the " + std::to_string(frame - first + 1) +
                  " frames that can live at frame " + std::to_string(frame));
    w.chunkLiving.resize(w.chunkLiving.size() + size_t((w.counts.back() + kChunk - 1) / kChunk), 0);
  }
  w.chunkFirst.push_back(int64_t(w.chunkLiving.size()));
  tbb::parallel_for(size_t(0), w.counts.size(), [&](size_t i) {
    int g = w.first + int(i);
    float age = float(frame - g);
    tbb::parallel_for(w.chunkFirst[i], w.chunkFirst[i + 1], [&](int64_t c) {
      int64_t k0 = (c - w.chunkFirst[i]) * kChunk, k1 = std::min(w.counts[i], k0 + kChunk), living = 0;
      for (int64_t k = k0; k < k1; ++k)
        living += sampleAttribute(spec.lifetime, random(spec.seed, g, uint64_t(k), kLifetime)) - age > 0;
      w.chunkLiving[size_t(c)] = living;
    });
  });
  w.living = std::accumulate(w.chunkLiving.begin(), w.chunkLiving.end(), int64_t(0));
  return w;
}

void fillFrame(const Spec& spec, const BirthWindow& w, Frame& out) {
  std::vector<int64_t> offset(w.chunkLiving.size() + 1, 0);
  for (size_t c = 0; c < w.chunkLiving.size(); ++c) offset[c + 1] = offset[c] + w.chunkLiving[c];
  out.particles.resize(size_t(offset.back()));
  tbb::parallel_for(size_t(0), w.counts.size(), [&](size_t i) {
    int g = w.first + int(i);
    tbb::parallel_for(w.chunkFirst[i], w.chunkFirst[i + 1], [&](int64_t c) {
      int64_t k0 = (c - w.chunkFirst[i]) * kChunk, k1 = std::min(w.counts[i], k0 + kChunk);
      Particle* slot = &out.particles[size_t(offset[size_t(c)])];
      for (int64_t k = k0; k < k1; ++k)
        if (particleAt(spec, g, uint32_t(k), w.frame, *slot)) ++slot;
    });
  });
}

}  // namespace lancer::particles
