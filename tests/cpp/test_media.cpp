// Media: the Henyey-Greenstein phase function and the tracking estimators.
//
//   - Phase.HenyeyGreensteinChiSquare: 400,000 directions drawn by sample() for g = -0.7,
//     0 and 0.9, binned in (cos theta, phi) about the arriving direction (40 x 8 cells),
//     against Simpson's integral of eval() over each cell: chi-square z-score < 4. Control:
//     directions drawn with another g (g + 0.1, or g - 0.1 for 0.9) fail against the same pdf.
//   - Phase.HenyeyGreensteinValues: pdf = value = eval, the density integrates to 1 and
//     its mean cosine is g.
//   - Tracking.*: a heterogeneous test medium (sigma_t rising linearly along the ray, four
//     loose majorant segments with a control below sigma_t, coloured) exercises what a grid
//     medium will: residual ratio tracking and plain ratio tracking estimate
//     exp(-int sigma_t) per channel; delta (spectral) tracking escapes with expected weight
//     T and scatters with expected weight int T sigma_s over each stretch of the ray. Each
//     has a control (the same estimator against the answer of a 10% denser medium) that
//     fails.
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <vector>

#include "core/media/medium.h"
#include "core/media/phase.h"
#include "core/media/tracking.h"
#include "core/sampling/warps.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

// --- chi-square of the phase function -------------------------------------------------
constexpr int kMuBins = 40, kPhiBins = 8;

// Wilson-Hilferty z-score of a chi-square statistic over `observed` against `expected`.
double chiSquareZ(const std::vector<double>& observed, const std::vector<double>& expected) {
  return test::chiSquare(observed, expected).z;
}

// Samples of `sampler`, binned about d = -wo, against the density `density(mu)`.
double phaseChiSquare(const PhaseFunction& sampler, const std::function<double(double)>& density,
                      int samples) {
  const Vec3f wo = normalize(Vec3f(0.3f, -0.5f, 0.8f));
  Frame frame(-wo);
  std::vector<double> observed(kMuBins * kPhiBins, 0.0), expected(observed.size(), 0.0);
  for (int k = 0; k < samples; ++k) {
    SampleStream s(99, 7, uint32_t(k));
    PhaseSample ps;
    REQUIRE(sampler.sample(wo, s.next2D(), ps));
    Vec3f local = frame.toLocal(ps.wi);
    float mu = std::clamp(local.z, -1.0f, 1.0f);
    int i = std::min(kMuBins - 1, int((mu + 1) * 0.5f * kMuBins));
    float phi = std::atan2(local.y, local.x);
    if (phi < 0) phi += 2 * kPi;
    int j = std::min(kPhiBins - 1, int(phi / (2 * kPi) * kPhiBins));
    observed[size_t(i * kPhiBins + j)] += 1;
  }
  // The density depends on mu alone: a cell holds (2 pi / kPhiBins) int p(mu) dmu.
  for (int i = 0; i < kMuBins; ++i) {
    double m0 = -1 + 2.0 * i / kMuBins, m1 = -1 + 2.0 * (i + 1) / kMuBins;
    const int n = 64;
    double h = (m1 - m0) / n, sum = 0;
    for (int a = 0; a <= n; ++a) sum += ((a == 0 || a == n) ? 1 : (a % 2 ? 4 : 2)) * density(m0 + a * h);
    double p = sum * h / 3 * (2 * M_PI / kPhiBins);
    for (int j = 0; j < kPhiBins; ++j) expected[size_t(i * kPhiBins + j)] = p * samples;
  }
  return chiSquareZ(observed, expected);
}

// --- a heterogeneous medium for the tracking tests ------------------------------------
// Along +x from the origin: sigma_t(x) = k_c (0.5 + x) for 0 <= x <= 2 (k per channel),
// empty elsewhere; albedo a per channel. Four majorant segments of length 0.5, each with
// a majorant 1.3x the largest sigma_t in it and a control 0.7x the smallest.
class RampMedium final : public Medium {
 public:
  RampMedium(Color k, Color albedo, float density = 1) : k_(k * density), albedo_(albedo) {}
  void majorants(const Vec3f& origin, const Vec3f& direction, float tMax,
                 MajorantVisitor& visitor) const override {
    REQUIRE(origin.x == 0);
    REQUIRE(direction.x == 1);
    for (int i = 0; i < 4; ++i) {
      MajorantSegment s;
      s.t0 = 0.5f * i;
      s.t1 = std::min(tMax, 0.5f * (i + 1));
      if (!(s.t0 < s.t1)) return;
      s.sigmaMajorant = k_ * (1.3f * (0.5f + s.t1));
      s.sigmaControl = control_ ? k_ * (0.7f * (0.5f + s.t0)) : Color(0.f);
      if (!visitor.visit(s)) return;
    }
  }
  MediumProperties at(const Vec3f& p) const override {
    Color sigmaT = p.x >= 0 && p.x <= 2 ? k_ * (0.5f + p.x) : Color(0.f);
    return {sigmaT * (Color(1.f) - albedo_), sigmaT * albedo_, Color(0.f)};
  }
  const PhaseFunction& phase() const override { return phase_; }
  bool scatters() const override { return !isBlack(albedo_); }
  std::string describe() const override { return "ramp"; }

  // exp(-int_0^t sigma_t) = exp(-k (0.5 t + t^2 / 2)) for t <= 2.
  Color exactTransmittance(float t) const {
    Color tau = k_ * (0.5f * t + 0.5f * t * t);
    return {std::exp(-tau.x), std::exp(-tau.y), std::exp(-tau.z)};
  }
  bool control_ = true;

 private:
  Color k_, albedo_;
  HenyeyGreenstein phase_{0.0f};
};

struct Estimate {
  Color mean, standardError;
};

template <typename F>
Estimate monteCarlo(int n, F sample) {
  Color sum(0.f), sum2(0.f);
  for (int i = 0; i < n; ++i) {
    SampleStream s(5, 11, uint32_t(i));
    Color x = sample(s);
    sum += x;
    sum2 += x * x;
  }
  Estimate e;
  e.mean = sum / float(n);
  Color var = sum2 / float(n) - e.mean * e.mean;
  e.standardError = Color(std::sqrt(std::max(0.0f, var.x) / n), std::sqrt(std::max(0.0f, var.y) / n),
                          std::sqrt(std::max(0.0f, var.z) / n));
  return e;
}

// Largest |mean - expected| / standard error over the channels.
float zScore(const Estimate& e, const Color& expected) {
  float z = 0;
  for (int c = 0; c < 3; ++c) {
    float se = std::max(e.standardError[c], 1e-7f);
    z = std::max(z, std::abs(e.mean[c] - expected[c]) / se);
  }
  return z;
}

const Vec3f kOrigin(0, 0, 0), kAlongX(1, 0, 0);
const Color kRampK(0.4f, 0.9f, 1.5f);

}  // namespace

TEST_CASE("Phase.HenyeyGreensteinChiSquare") {
  for (float g : {-0.7f, 0.0f, 0.9f}) {
    HenyeyGreenstein hg(g);
    double z = phaseChiSquare(
        hg, [&](double mu) { return double(hg.density(float(mu))); }, 400000);
    INFO("g = " << g << ": z = " << z);
    CHECK(z < 4);
    // Control: samples drawn with another g do not follow this g's density.
    float gOther = g < 0.5f ? g + 0.1f : g - 0.1f;
    HenyeyGreenstein other(gOther);
    double zControl = phaseChiSquare(
        other, [&](double mu) { return double(hg.density(float(mu))); }, 400000);
    INFO("control, sampled with g = " << gOther << ": z = " << zControl);
    CHECK(zControl > 4);
  }
}

TEST_CASE("Phase.HenyeyGreensteinValues") {
  for (float g : {-0.7f, 0.0f, 0.3f, 0.9f}) {
    HenyeyGreenstein hg(g);
    // The density integrates to 1 over the sphere (Simpson in mu, 2000 intervals).
    const int n = 2000;
    double sum = 0;
    for (int a = 0; a <= n; ++a)
      sum += ((a == 0 || a == n) ? 1 : (a % 2 ? 4 : 2)) * hg.density(-1 + 2.0f * a / n);
    CHECK(std::abs(sum * (2.0 / n) / 3 * 2 * M_PI - 1) < 1e-3);
    // pdf = value = eval, and the mean cosine of the samples is g.
    const Vec3f wo = normalize(Vec3f(-0.2f, 0.9f, 0.1f));
    double mean = 0, mean2 = 0;
    const int samples = 100000;
    for (int k = 0; k < samples; ++k) {
      SampleStream s(3, 1, uint32_t(k));
      PhaseSample ps;
      REQUIRE(hg.sample(wo, s.next2D(), ps));
      REQUIRE(ps.value == ps.pdf);
      REQUIRE(std::abs(ps.pdf - hg.eval(wo, ps.wi)) <= 1e-3f * ps.pdf);
      REQUIRE(std::abs(hg.pdf(wo, ps.wi) - hg.eval(wo, ps.wi)) == 0);
      double mu = dot(-wo, ps.wi);
      mean += mu;
      mean2 += mu * mu;
    }
    mean /= samples;
    double se = std::sqrt((mean2 / samples - mean * mean) / samples);
    INFO("g = " << g << ": mean cosine " << mean << " +- " << se);
    CHECK(std::abs(mean - g) < 4 * se + 1e-4);
  }
}

TEST_CASE("Tracking.RatioTrackingTransmittance") {
  RampMedium medium(kRampK, Color(0.5f));
  for (float t : {0.3f, 1.2f, 2.0f}) {
    Color exact = medium.exactTransmittance(t);
    for (bool control : {true, false}) {
      medium.control_ = control;  // residual ratio tracking, or plain ratio tracking
      Estimate e =
          monteCarlo(40000, [&](SampleStream& s) { return transmittance(medium, kOrigin, kAlongX, t, s); });
      RampMedium denser(kRampK, Color(0.5f), 1.1f);
      INFO("t = " << t << (control ? " residual" : " plain") << ": " << e.mean.x << " " << e.mean.y << " "
                  << e.mean.z << " +- " << e.standardError.y << ", exact " << exact.x << " " << exact.y << " "
                  << exact.z);
      CHECK(zScore(e, exact) < 4);
      CHECK(zScore(e, denser.exactTransmittance(t)) > 4);  // control
    }
  }
  // Beyond the medium's extent nothing more is taken away.
  medium.control_ = true;
  Estimate far =
      monteCarlo(20000, [&](SampleStream& s) { return transmittance(medium, kOrigin, kAlongX, 1e30f, s); });
  CHECK(zScore(far, medium.exactTransmittance(2)) < 4);
}

TEST_CASE("Tracking.DeltaTrackingEscapeAndCollisions") {
  // A coloured albedo, so that null collisions and the spectral weights both act.
  const Color albedo(0.9f, 0.6f, 0.3f);
  RampMedium medium(kRampK, albedo);
  RampMedium denser(kRampK, albedo, 1.1f);
  const float tMax = 1.7f;
  const int n = 80000;
  // Escape: E[beta 1{no scattering}] = T(tMax).
  Estimate escaped = monteCarlo(n, [&](SampleStream& s) {
    Color beta(1.f), radiance(0.f);
    MediumScattering ms;
    return sampleFreeFlight(medium, kOrigin, kAlongX, tMax, s, beta, radiance, ms) ? Color(0.f) : beta;
  });
  INFO("escape " << escaped.mean.x << " " << escaped.mean.y << " " << escaped.mean.z);
  CHECK(zScore(escaped, medium.exactTransmittance(tMax)) < 4);
  CHECK(zScore(escaped, denser.exactTransmittance(tMax)) > 4);
  // Scattering in [a, b]: E[beta 1{scatter in [a,b]}] = int_a^b T(t) sigma_s(t) dt.
  const float stretches[][2] = {{0.0f, 0.4f}, {0.4f, 1.0f}, {1.0f, 1.7f}};
  for (const auto& ab : stretches) {
    float a = ab[0], b = ab[1];
    auto expectedScatter = [&](const RampMedium& m) {
      const int q = 400;
      Color sum(0.f);
      for (int i = 0; i <= q; ++i) {
        float t = a + (b - a) * i / q;
        float w = (i == 0 || i == q) ? 1.0f : (i % 2 ? 4.0f : 2.0f);
        sum += m.exactTransmittance(t) * m.at(Vec3f(t, 0, 0)).sigmaS * w;
      }
      return sum * ((b - a) / q / 3);
    };
    Estimate scattered = monteCarlo(n, [&](SampleStream& s) {
      Color beta(1.f), radiance(0.f);
      MediumScattering ms;
      bool hit = sampleFreeFlight(medium, kOrigin, kAlongX, tMax, s, beta, radiance, ms);
      return hit && ms.t >= a && ms.t < b ? beta : Color(0.f);
    });
    INFO("scatter in [" << a << ", " << b << "]: " << scattered.mean.x << " " << scattered.mean.y << " "
                        << scattered.mean.z);
    CHECK(zScore(scattered, expectedScatter(medium)) < 4);
    CHECK(zScore(scattered, expectedScatter(denser)) > 4);
  }
}

TEST_CASE("Tracking.HomogeneousIsExact") {
  auto fog = test::build<Medium>(
      TypeCategory::Medium, test::json(R"({"type":"homogeneous","sigma_a":[0.1,0.2,0.3],"sigma_s":0.5})"));
  SampleStream s(1, 2, 3);
  Color t = transmittance(*fog, kOrigin, kAlongX, 2.0f, s);
  CHECK(s.dimension() == 0);  // no collision drawn: the control is sigma_t
  CHECK(t.x == Approx(std::exp(-1.2)).epsilon(1e-6));
  CHECK(t.y == Approx(std::exp(-1.4)).epsilon(1e-6));
  CHECK(t.z == Approx(std::exp(-1.6)).epsilon(1e-6));
  Color infinite = transmittance(*fog, kOrigin, kAlongX, std::numeric_limits<float>::infinity(), s);
  CHECK(isBlack(infinite));
  CHECK(fog->scatters());
  CHECK_FALSE(fog->emits());
  auto vacuumLike =
      test::build<Medium>(TypeCategory::Medium, test::json(R"({"type":"homogeneous","sigma_a":0})"));
  CHECK(transmittance(*vacuumLike, kOrigin, kAlongX, std::numeric_limits<float>::infinity(), s) ==
        Color(1.f));
}
