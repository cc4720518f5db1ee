// Perlin gradient noise (core/textures/noise.cpp, compiled into this test) and the solid
// textures of the textures plugin (built through the registry from small dicts): range,
// mean, lattice zeros, the analytic gradient, octave clamping, each type's range, the
// seed's "regular" formula, the exact derivatives of "waves", and parameter errors.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <random>

#include "core/textures/noise.h"
#include "core/textures/texture.h"
#include "test_helpers.h"

using namespace lancer;
namespace noise = lancer::noise;

namespace {

std::unique_ptr<Texture> texture(const char* dict) {
  return test::build<Texture>(TypeCategory::Texture, test::json(dict));
}

Vec3f randomPoint(std::mt19937& rng, float extent) {
  std::uniform_real_distribution<float> d(-extent, extent);
  float x = d(rng), y = d(rng), z = d(rng);
  return {x, y, z};
}

TextureQuery at(const Vec3f& p) {
  TextureQuery q;
  q.p = q.objectP = p;
  return q;
}

}  // namespace

TEST_CASE("Noise.Deterministic", "[noise]") {
  Vec3f p{0.3f, 1.7f, -2.4f};
  float a = noise::perlin(p), b = noise::perlin(p);
  REQUIRE(a == b);
  // The fixed seed fixes the permutation: this value changes only if the noise does.
  REQUIRE(a == Approx(-0.562735856).margin(1e-6));
  REQUIRE(noise::perlin(Vec3f(10.25f, -3.5f, 7.75f)) == Approx(-0.298234403).margin(1e-6));
}

TEST_CASE("Noise.RangeMeanAndMeanAbs", "[noise]") {
  std::mt19937 rng(1);
  const int n = 1000000;
  double sum = 0, sumAbs = 0;
  float lo = 0, hi = 0;
  for (int i = 0; i < n; ++i) {
    float v = noise::perlin(randomPoint(rng, 300));
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    sum += v;
    sumAbs += std::abs(v);
  }
  double mean = sum / n, meanAbs = sumAbs / n;
  std::printf(
      "Noise.RangeMeanAndMeanAbs: 1e6 random points in [-300,300]^3: min %.6f max %.6f mean %.6f mean|n| "
      "%.6f\n",
      lo, hi, mean, meanAbs);
  REQUIRE(lo >= -1.0f);
  REQUIRE(hi <= 1.0f);
  REQUIRE(std::abs(mean) < 0.02);
  REQUIRE(std::abs(meanAbs - noise::kMeanAbsPerlin) < 0.005);
}

TEST_CASE("Noise.BoundIsNearlyReachedNeverExceeded", "[noise]") {
  // The raw blend's bound B(p) (noise.h) peaks at 1.0363 near (0.48, 0.645, 0.5) of a cell
  // and its mirror images. A search of every cell of the period there (7 s, not run here)
  // found the largest |noise| at this point, raw 1.03504: the division by kRawBound is
  // needed, and it keeps the noise below 1 with little range lost.
  float v = std::abs(noise::perlin(Vec3f(244.5f, 92.48f, 176.355f)));
  std::printf("Noise.BoundIsNearlyReachedNeverExceeded: |n(244.5, 92.48, 176.355)| = %.6f (raw %.6f)\n", v,
              v * noise::kRawBound);
  REQUIRE(v <= 1.0f);
  REQUIRE(v > 0.997f);
  REQUIRE(v * noise::kRawBound > 1.03f);
}

TEST_CASE("Noise.ZeroAtIntegerLattice", "[noise]") {
  for (int x = -6; x <= 6; ++x)
    for (int y = -6; y <= 6; ++y)
      for (int z = -6; z <= 6; ++z) REQUIRE(noise::perlin(Vec3f(float(x), float(y), float(z))) == 0.0f);
  for (float far : {1e4f, -1e4f, 1e4f + 1, 123457.f, -65537.f, 16777216.f, -3e9f})
    for (float other : {0.f, -1.f, 255.f, 256.f, 9999.f}) {
      REQUIRE(noise::perlin(Vec3f(far, other, -other)) == 0.0f);
      REQUIRE(noise::perlin(Vec3f(other, far, far)) == 0.0f);
    }
  // Not zero in between, and zero for non-finite points.
  REQUIRE(noise::perlin(Vec3f(0.5f, 0.5f, 0.5f)) != 0.0f);
  REQUIRE(noise::perlin(Vec3f(NAN, 0.5f, 0.5f)) == 0.0f);
}

TEST_CASE("Noise.GradientMatchesCentralDifferences", "[noise]") {
  std::mt19937 rng(2);
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    Vec3f p = randomPoint(rng, 6);
    Vec3f g;
    float v = noise::perlin(p, g);
    REQUIRE(v == noise::perlin(p));
    for (int k = 0; k < 3; ++k) {
      Vec3f a = p, b = p;
      a[k] += 1e-3f;
      b[k] -= 1e-3f;
      double fd = (double(noise::perlin(a)) - noise::perlin(b)) / (double(a[k]) - b[k]);
      worst = std::max(worst, std::abs(fd - g[k]));
    }
  }
  INFO("worst |analytic - central difference| " << worst);
  REQUIRE(worst < 2e-3);
}

TEST_CASE("Noise.OctaveWeightRule", "[noise]") {
  REQUIRE(noise::octaveWeight(1, 0) == 1);
  REQUIRE(noise::octaveWeight(1, 0.25f) == Approx(1));         // feature size 1 = 4 footprints
  REQUIRE(noise::octaveWeight(1, 0.375f) == Approx(1.0 / 3));  // 2.67 footprints
  REQUIRE(noise::octaveWeight(1, 0.5f) == 0);                  // 2 footprints
  REQUIRE(noise::octaveWeight(8, 0.5f / 8) == 0);
  REQUIRE(noise::amplitudeSum(3, 0.5f) == Approx(1.75));
}

TEST_CASE("Noise.FbmOctaveClampingReducesVariance", "[noise]") {
  std::mt19937 rng(3);
  std::vector<Vec3f> points(20000);
  for (Vec3f& p : points) p = randomPoint(rng, 100);
  auto moments = [&](float w, bool turbulence, double& mean, double& variance) {
    double s = 0, s2 = 0;
    for (const Vec3f& p : points) {
      double v = turbulence ? noise::turbulence(p, 6, 2, 0.5f, w) : noise::fbm(p, 6, 2, 0.5f, w);
      s += v;
      s2 += v * v;
    }
    mean = s / points.size();
    variance = s2 / points.size() - mean * mean;
  };
  double previous = 1e9, m, v;
  for (float w : {0.f, 0.01f, 0.03f, 0.08f, 0.2f}) {
    moments(w, false, m, v);
    INFO("fbm footprint " << w << ": variance " << v);
    REQUIRE(v < previous);
    previous = v;
  }
  moments(0.5f, false, m, v);
  REQUIRE(v == 0);  // every octave gone: fbm is its mean, 0
  // Zero footprint keeps every octave: the full sum.
  Vec3f p{1.3f, -0.7f, 2.2f};
  float full = 0;
  for (int i = 0; i < 6; ++i)
    full += std::pow(0.5f, i) * noise::perlin(p * std::pow(2.f, i) + noise::kOctaveOffset * i);
  REQUIRE(noise::fbm(p, 6, 2, 0.5f) == Approx(full).margin(1e-6));
  // Turbulence: less variance too, but its mean stays (faded octaves give their mean).
  double m0, v0;
  moments(0, true, m0, v0);
  previous = v0;
  for (float w : {0.02f, 0.2f, 1.0f}) {
    moments(w, true, m, v);
    REQUIRE(v < previous);
    REQUIRE(m == Approx(m0).epsilon(0.03));
    previous = v;
  }
}

TEST_CASE("SolidTextures.BuildAndStayInRange", "[noise][textures]") {
  const char* dicts[] = {
      R"({"type":"noise","color1":[0.1,0.2,0.3],"color2":[0.9,0.5,0.7],"scale":3})",
      R"({"type":"fbm","octaves":5,"gain":0.6,"lacunarity":2.2,"color1":0.1,"color2":0.8,"space":"world"})",
      R"({"type":"turbulence","octaves":8,"color2":[1,0.5,0.2],"scale":2})",
      R"({"type":"marble","colors":[1,[0.5,0.5,0.6],[0.1,0.1,0.2],0.7],"axis":"z","amplitude":3})",
      R"({"type":"marble"})",
      R"({"type":"wood","rings":5,"axis":"x","transform":[{"rotate":[0,0,1,30]},{"translate":[0.1,0,0]}]})",
      R"({"type":"wood"})",
      R"({"type":"regular","fact":2.5,"a":3,"b":2,"c":0.5,"d":2})",
      R"({"type":"checker","space":"object"})",
  };
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> footprint(0, 0.3f);
  for (const char* dict : dicts) {
    INFO(dict);
    auto t = texture(dict);
    Color hi = t->maxValue();
    for (int i = 0; i < 2000; ++i) {
      TextureQuery q = at(randomPoint(rng, 5));
      if (i % 2) q.dpdx = Vec3f(footprint(rng), 0, 0), q.dpdy = Vec3f(0, footprint(rng), 0);
      Color c = t->evaluate(q);
      float s = t->evaluateScalar(q);
      REQUIRE(isFinite(c));
      for (int k = 0; k < 3; ++k) {
        REQUIRE(c[k] >= 0);
        REQUIRE(c[k] <= hi[k] * (1 + 1e-6f));
      }
      REQUIRE(s >= 0);
      REQUIRE(s <= 1);
    }
  }
}

TEST_CASE("SolidTextures.ScalarIsTheBlendParameter", "[noise][textures]") {
  // evaluateScalar is t, and evaluate is (1 - t) color1 + t color2: not the channel mean.
  auto t = texture(R"({"type":"fbm","color1":[1,0,0],"color2":[0,0,1]})");
  for (float x : {0.1f, 0.7f, 2.3f}) {
    TextureQuery q = at({x, 0.4f, -1.1f});
    float s = t->evaluateScalar(q);
    Color c = t->evaluate(q);
    REQUIRE(c.x == Approx(1 - s));
    REQUIRE(c.z == Approx(s));
    REQUIRE(s == Approx(0.5 + 0.5 * noise::fbm({x, 0.4f, -1.1f}, 6, 2, 0.5f) / noise::amplitudeSum(6, 0.5f)));
  }
  auto n = texture(R"({"type":"noise","scale":2})");
  REQUIRE(n->evaluateScalar(at({0.3f, 0.1f, 0.2f})) == Approx(0.5 + 0.5 * noise::perlin({0.6f, 0.2f, 0.4f})));
  // A footprint past the rule's limit leaves the mean.
  TextureQuery wide = at({0.3f, 0.1f, 0.2f});
  wide.dpdx = {0.3f, 0, 0};  // 0.6 in texture space: features of size 1 < 2 footprints
  REQUIRE(n->evaluateScalar(wide) == 0.5f);
}

TEST_CASE("SolidTextures.ObjectSpaceFollowsTheObject", "[noise][textures]") {
  auto object = texture(R"({"type":"marble"})");
  auto world = texture(R"({"type":"marble","space":"world"})");
  TextureQuery a = at({0.2f, 0.3f, 0.4f}), b = a;
  b.p = {5.2f, -1.3f, 0.9f};  // the object moved; its own point did not
  REQUIRE(object->evaluateScalar(a) == object->evaluateScalar(b));
  REQUIRE(world->evaluateScalar(a) != world->evaluateScalar(b));
  // The footprint is measured in object space: toObject scales it.
  Linear3 half;
  half.m[0] = half.m[4] = half.m[8] = 0.05f;
  auto n = texture(R"({"type":"noise"})");
  TextureQuery q = at({0.3f, 0.1f, 0.2f});
  q.dpdx = {1, 0, 0};  // 1 in world space: noise gone; 0.05 in object space: all there
  REQUIRE(n->evaluateScalar(q) == 0.5f);
  q.toObject = &half;
  REQUIRE(n->evaluateScalar(q) == Approx(0.5 + 0.5 * noise::perlin(q.objectP)));
  // A transform scale of 2 is a scale key of 0.5.
  auto t1 = texture(R"({"type":"wood","transform":[{"scale":2}]})");
  auto t2 = texture(R"({"type":"wood","scale":0.5})");
  for (float x : {0.1f, 0.9f, 1.7f})
    REQUIRE(t1->evaluateScalar(at({x, 0.2f, 0.3f})) ==
            Approx(t2->evaluateScalar(at({x, 0.2f, 0.3f}))).margin(1e-5));
}

TEST_CASE("SolidTextures.RegularMatchesTheSeedFormula", "[noise][textures]") {
  const double fact = 2.5, A = 3, B = 2, C = 0.5, D = 2, scale = 1.5;
  auto t = texture(R"({"type":"regular","fact":2.5,"a":3,"b":2,"c":0.5,"d":2,"scale":1.5,
                       "color1":[0,0.2,1],"color2":[1,0.2,0]})");
  std::mt19937 rng(5);
  for (int i = 0; i < 200; ++i) {
    Vec3f p = randomPoint(rng, 2);
    Vec3f P = p * float(scale);
    double x = P.x, y = P.y;
    double T = fact * std::sin(2 * M_PI *
                               (A * x + B / 10 * (C * noise::perlin(P) + 1 + std::cos(2 * M_PI * D * y))));
    double expected = 0.5 + 0.5 * T / fact;
    REQUIRE(t->evaluateScalar(at(p)) == Approx(expected).margin(2e-5));
    Color c = t->evaluate(at(p));
    REQUIRE(c.x == Approx(expected).margin(2e-5));
    REQUIRE(c.z == Approx(1 - expected).margin(2e-5));
  }
  // At a lattice point random = 0: T = fact sin(2 pi (a x + b/10 (1 + cos(2 pi d y)))).
  auto plain = texture(R"({"type":"regular","a":0.25,"b":1,"c":7,"d":1})");
  // x = 1, y = 0: sin(2 pi (0.25 + 0.2)) = sin(0.9 pi).
  REQUIRE(plain->evaluateScalar(at({1, 0, 0})) == Approx(0.5 + 0.5 * std::sin(0.9 * M_PI)).margin(1e-6));
}

TEST_CASE("SolidTextures.WavesDerivativesMatchFiniteDifferences", "[noise][textures]") {
  auto t = texture(R"({"type":"waves","amplitude":0.05,"fu":3,"fv":5})");
  REQUIRE(t->maxValue() == Color(1.f));
  std::mt19937 rng(6);
  std::uniform_real_distribution<float> u01(0, 1);
  for (int i = 0; i < 500; ++i) {
    TextureQuery q;
    q.uv = {u01(rng), u01(rng)};
    float F = t->evaluateScalar(q);
    REQUIRE(F ==
            Approx(0.05 * std::sin(2 * M_PI * 3 * q.uv.x) * std::sin(2 * M_PI * 5 * q.uv.y)).margin(1e-6));
    REQUIRE(t->evaluate(q).x == Approx(0.5 + 0.5 * F / 0.05).margin(1e-5));
    float du, dv;
    REQUIRE(t->scalarDerivatives(q, du, dv));
    const float h = 1e-3f;
    TextureQuery a = q, b = q;
    a.uv.x += h;
    b.uv.x -= h;
    REQUIRE(du == Approx((t->evaluateScalar(a) - t->evaluateScalar(b)) / (a.uv.x - b.uv.x)).margin(2e-3));
    a = q, b = q;
    a.uv.y += h;
    b.uv.y -= h;
    REQUIRE(dv == Approx((t->evaluateScalar(a) - t->evaluateScalar(b)) / (a.uv.y - b.uv.y)).margin(2e-3));
  }
}

TEST_CASE("SolidTextures.ParameterErrors", "[noise][textures]") {
  REQUIRE_THROWS_WITH(texture(R"({"type":"noise","colour":1})"), "test: x.colour: unknown key");
  REQUIRE_THROWS_WITH(texture(R"({"type":"waves","space":"object"})"), "test: x.space: unknown key");
  REQUIRE_THROWS_WITH(texture(R"({"type":"fbm","space":"uv"})"),
                      "test: x.space: expected one of 'object', 'world', got 'uv'");
  REQUIRE_THROWS_WITH(texture(R"({"type":"fbm","lacunarity":1})"),
                      "test: x.lacunarity: expected a lacunarity > 1, got 1");
  REQUIRE_THROWS_WITH(texture(R"({"type":"turbulence","octaves":17})"),
                      "test: x.octaves: expected at most 16 octaves, got 17");
  REQUIRE_THROWS_WITH(texture(R"({"type":"marble","colors":[1]})"),
                      "test: x.colors: expected a list of 2 or more colours, got [1]");
  REQUIRE_THROWS_WITH(texture(R"({"type":"marble","colors":[1,[1,-1,0]]})"),
                      "test: x.colors[1]: expected a non-negative number or a triple of them, got [1,-1,0]");
  REQUIRE_THROWS_WITH(texture(R"({"type":"regular","fact":0})"),
                      "test: x.fact: expected a non-zero number, got 0");
  REQUIRE_THROWS_WITH(texture(R"({"type":"wood","axis":"w"})"),
                      "test: x.axis: expected one of 'x', 'y', 'z', got 'w'");
}
