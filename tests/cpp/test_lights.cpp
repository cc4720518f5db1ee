// Lights in physical units: each light's falloff against its formula.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/lights/environment_light.h"
#include "core/lights/light.h"
#include "core/sampling/sample_stream.h"
#include "test_helpers.h"

using namespace lancer;

namespace {
LightSample sampleAt(const Light& light, Vec3f p, uint32_t index = 0) {
  SampleStream s(0, 0, index);
  LightSample ls;
  REQUIRE(light.sample(p, s, ls));
  return ls;
}
}  // namespace

TEST_CASE("Light.PointInverseSquare") {
  auto light = test::build<Light>(TypeCategory::Light, test::json(R"({"type":"point","position":[0,4,0],"intensity":[8,4,2]})"));
  for (float r : {1.0f, 2.0f, 4.0f}) {
    LightSample ls = sampleAt(*light, {0, 4 - r, 0});
    REQUIRE(ls.value.x == Approx(8 / (r * r)));
    REQUIRE(ls.value.z == Approx(2 / (r * r)));
    REQUIRE(ls.distance == Approx(r));
    REQUIRE(length(ls.wi - Vec3f(0, 1, 0)) < 1e-6f);
  }
}

TEST_CASE("Light.SpotFalloffAndCutoff") {
  auto light = test::build<Light>(
      TypeCategory::Light,
      test::json(R"({"type":"spot","position":[0,1,0],"direction":[0,-1,0],"intensity":10,"concentration":4,"cutoff":30})"));
  for (double degrees : {0.0, 10.0, 25.0, 29.9}) {
    double a = degrees * M_PI / 180;
    Vec3f p(float(std::tan(a)), 0, 0);
    LightSample ls = sampleAt(*light, p);
    double r2 = 1 + std::tan(a) * std::tan(a);
    REQUIRE(ls.value.x == Approx(10 * std::pow(std::cos(a), 4) / r2).epsilon(1e-5));
  }
  // Beyond the cut-off (hard edge) the light gives nothing.
  SampleStream s(0, 0, 0);
  LightSample ls;
  REQUIRE_FALSE(light->sample({float(std::tan(30.1 * M_PI / 180)), 0, 0}, s, ls));
}

TEST_CASE("Light.DirectionalIsIrradiance") {
  auto light = test::build<Light>(TypeCategory::Light, test::json(R"({"type":"directional","direction":[0,-2,0],"intensity":3})"));
  LightSample near = sampleAt(*light, {0, 0, 0}), far = sampleAt(*light, {100, -1e4f, 7});
  REQUIRE(near.value.x == 3);
  REQUIRE(far.value.x == 3);
  REQUIRE(near.atInfinity);
  REQUIRE(near.wi == Vec3f(0, 1, 0));
}

TEST_CASE("Light.AreaEstimatesIrradiance") {
  // A unit-radiance square of side 2 at height h above a point, facing down: the
  // irradiance at the point below its centre is, for a square of half-side a at h,
  //   E = 4 L [ a / sqrt(a^2 + h^2) atan(a / sqrt(a^2 + h^2)) ]   (two-axis form).
  auto scene = test::scene(R"({"lights":[{"type":"area","radiance":1,
     "shape":{"type":"quad","corner":[-1,2,-1],"edge_u":[2,0,0],"edge_v":[0,0,2]}}]})");
  const Light& light = *scene->lights[0];
  double a = 1, h = 2, s = std::sqrt(a * a + h * h);
  double expected = 4 * (a / s) * std::atan(a / s);
  double sum = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    SampleStream samples(7, 0, uint32_t(i));
    LightSample ls;
    if (light.sample({0, 0, 0}, samples, ls)) sum += ls.value.x * ls.wi.y;  // times cos(theta) at the receiver
  }
  REQUIRE(sum / n == Approx(expected).epsilon(5e-3));
  // One-sided: seen from above (behind its emitting side) it gives nothing.
  SampleStream samples(0, 0, 0);
  LightSample ls;
  REQUIRE_FALSE(light.sample({0, 4, 0}, samples, ls));
}

// An environment's rotate reaches the light as a double and is reduced modulo 360 there:
// an angle beyond float range (1e39, 1e300: Inf as a float, whose sine is NaN) crashed
// the lookup with NaN texel coordinates (issue 11), and a large angle that a float holds
// (1e30) kept no digit of its fraction of a turn once in radians. Each must give the
// lookups of its remainder modulo 360.
TEST_CASE("Light.EnvironmentRotateBeyondFloatRange") {
  std::vector<Color> texels;
  for (int k = 0; k < 8; ++k) texels.push_back(Color(float(k + 1), 0.5f, float(8 - k)));
  for (double angle : {1e30, 3e38, 1e39, 1e300, -1e300, 720.0 + 30.0}) {
    CAPTURE(angle);
    EnvironmentLight big(texels, 4, 2, 1.0f, angle);
    EnvironmentLight reduced(texels, 4, 2, 1.0f, std::fmod(angle, 360.0));
    SampleStream samples(0, 0, 0);
    for (int i = 0; i < 64; ++i) {
      Vec2f u = samples.next2D();
      Vec3f d = normalize(Vec3f(u.x - 0.5f, u.y - 0.5f, 0.3f));
      Color c = big.eval(d);
      CHECK(isFinite(c));
      CHECK(c == reduced.eval(d));
      CHECK(big.pdf(d) == reduced.pdf(d));
      Vec3f wi;
      Color value;
      float pdf = 0;
      REQUIRE(big.sampleDirection(u, wi, value, pdf));
      CHECK(std::abs(length(wi) - 1) < 1e-5f);
      CHECK(isFinite(value));
      CHECK(pdf > 0);
    }
  }
}
