// The material "hair" (plugin hair): Chiang et al. 2016's fibre scattering
// (plugins/hair/hair_scattering.h, hair_material.cpp).
//
// Conventions checked here: eval(wo, wi) |n . wi| = S(wo, wi), the fibre's scattering per
// solid angle of wi over the whole sphere; sample() returns weight S / pdf with pdf in
// solid angle. The shading contexts are those of a curve hit (core/geometry/curves.h):
// dpdu the tangent, dpdv = b r across, uv.y = h, n = ng the tube's normal facing wo.
//
// Each test has a control that fails the same assertion (in the test where it can be run
// alongside, otherwise tried once by hand and noted).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "core/materials/material.h"
#include "core/render/renderer.h"
#include "core/sampling/sample_stream.h"
#include "core/sampling/warps.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

const bool kTestPluginPath = test::putTestPluginsFirst();

std::unique_ptr<Material> hair(const std::string& json) {
  return test::build<Material>(TypeCategory::Material, Json::parse(json));
}

// A number with all of its digits, for JSON.
std::string num(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.12g", x);
  return text;
}

std::string hairJson(double betaM, double betaN, const std::string& extra = "") {
  return "{\"type\": \"hair\", \"beta_m\": " + num(betaM) + ", \"beta_n\": " + num(betaN) +
         (extra.empty() ? "" : ", " + extra) + "}";
}

// The shading context of a hit at offset h on a straight fibre of tangent t seen from wo,
// as a round curve reports it: b = (d x t) / |d x t| with d = -wo, dpdv = b r, n the
// tube's normal h b + sqrt(1 - h^2) (wo's part across t). dpdu is deliberately not unit.
ShadingContext fiberContext(const Vec3f& t, const Vec3f& wo, float h) {
  ShadingContext sc;
  sc.wo = normalize(wo);
  Vec3f tangent = normalize(t);
  Vec3f across = sc.wo - tangent * dot(sc.wo, tangent);
  Vec3f z = normalize(across);
  Vec3f b = normalize(cross(-sc.wo, tangent));
  sc.n = sc.ng = normalize(b * h + z * std::sqrt(std::max(0.0f, 1 - h * h)));
  sc.texture.dpdu = tangent * 2.5f;
  sc.texture.dpdv = b * 0.01f;
  sc.texture.uv = Vec2f(0.3f, h);
  return sc;
}

Vec3f randomDirection(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0, 1);
  return squareToUniformSphere(Vec2f{u(rng), u(rng)});
}

// The integral over the sphere of eval |n . wi| (per channel's mean) at offset h, by
// uniform sampling of the sphere along a spherical Fibonacci lattice: N points of equal
// area, z_k = 1 - (2k + 1) / N, phi_k = 2 pi k / golden ratio, a deterministic uniform
// sampling that resolves the narrow lobes (beta = 0.1) far better than independent
// samples.
double furnaceIntegral(const Material& m, const Vec3f& t, const Vec3f& wo, float h, int samples) {
  ShadingContext sc = fiberContext(t, wo, h);
  const double goldenStep = 2 * M_PI * 0.6180339887498949;
  double sum = 0;
  for (int k = 0; k < samples; ++k) {
    double z = 1 - (2 * k + 1) / double(samples), r = std::sqrt(std::max(0.0, 1 - z * z)),
           phi = goldenStep * k;
    Vec3f wi(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
    Color f = m.eval(sc, wi);
    sum += channelMean(f) * std::abs(dot(sc.n, wi));
  }
  return sum / samples * 4 * M_PI;
}

// The mean weight of sample() (absorbed samples count 0), h over [-1, 1].
double sampledFurnace(const Material& m, const Vec3f& t, const Vec3f& wo, int samples, uint64_t seed) {
  double sum = 0;
  for (int k = 0; k < samples; ++k) {
    SampleStream s(seed, 0, uint32_t(k));
    ShadingContext sc = fiberContext(t, wo, -1 + 2 * s.next1D());
    BsdfSample bs;
    float uLobe = s.next1D();
    if (m.sample(sc, uLobe, s.next2D(), bs)) sum += channelMean(bs.weight);
  }
  return sum / samples;
}

}  // namespace

// pbrt-v4's white furnace: a lossless fibre (sigma_a = 0) scatters all that it receives, for
// every roughness. For beta_m, beta_n in {0.1, 0.3, 0.5, 0.7, 0.9}, a random wo and a
// random tangent each, at two random offsets h: the integral of eval |n . wi| over the
// sphere (20,000 uniformly spread directions) lies in [0.95, 1.05], and the mean weight
// of sample() (5,000 samples, h over [-1, 1]) in [0.99, 1.01]. Measured (printed): the
// integral 0.9996 to 1.0008 (the model conserves energy exactly: a 3000 x 3000 grid in
// (theta, phi) gave 1 to 3e-6); the mean weight 1 to 1e-6 (each weight is S / pdf, and
// pdf = S when sigma_a = 0).
// Controls, tried by hand: an eval that forgot its division by |n . wi| (returning S)
// put the integral at 0.35 to 0.99, 47 of the 50 cases outside the band (and failed the
// weight check of HairBsdf.SamplingMatchesPdf); dropping the residual lobe A_3 left the
// integral at 0.94 to 1.00 (1 case out: the band is loose) but the mean weight at 0.970
// to 0.993, 8 of the 25 outside. HairBsdf.AbsorptionDarkens is the control run here.
TEST_CASE("HairBsdf.WhiteFurnace") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uh(-1, 1);
  double lo = 1e9, hi = -1e9, loW = 1e9, hiW = -1e9;
  uint64_t seed = 1;
  for (double betaM = 0.1; betaM < 1; betaM += 0.2)
    for (double betaN = 0.1; betaN < 1; betaN += 0.2) {
      auto m = hair(hairJson(betaM, betaN, "\"sigma_a\": 0"));
      Vec3f t = randomDirection(rng), wo = randomDirection(rng);
      for (int k = 0; k < 2; ++k) {
        float h = uh(rng);
        double integral = furnaceIntegral(*m, t, wo, h, 20000);
        INFO("beta_m " << betaM << " beta_n " << betaN << " h " << h << ": integral " << integral);
        CHECK(integral >= 0.95);
        CHECK(integral <= 1.05);
        lo = std::min(lo, integral);
        hi = std::max(hi, integral);
      }
      double weight = sampledFurnace(*m, t, wo, 5000, seed++);
      INFO("beta_m " << betaM << " beta_n " << betaN << ": mean weight " << weight);
      CHECK(weight >= 0.99);
      CHECK(weight <= 1.01);
      loW = std::min(loW, weight);
      hiW = std::max(hiW, weight);
    }
  std::printf("hair white furnace: integral %.5f to %.5f, mean sampled weight %.6f to %.6f\n", lo, hi, loW,
              hiW);
}

// The control of the furnace: absorption (sigma_a > 0, here the default brown and a
// light sigma_a) takes energy out, in both estimates, and the lighter absorber less.
TEST_CASE("HairBsdf.AbsorptionDarkens") {
  Vec3f t(0, 0, 1), wo = normalize(Vec3f(1, 0.2f, 0.3f));
  auto brown = hair(hairJson(0.3, 0.3));  // eumelanin 1.3
  auto light = hair(hairJson(0.3, 0.3, "\"sigma_a\": 0.05"));
  // The integral averaged over h (the midpoints of 20 intervals), against the sampled mean
  // over h.
  double b = 0, l = 0;
  for (int k = 0; k < 20; ++k) {
    float h = -1 + (2 * k + 1) / 20.0f;
    b += furnaceIntegral(*brown, t, wo, h, 2000) / 20;
    l += furnaceIntegral(*light, t, wo, h, 2000) / 20;
  }
  double bw = sampledFurnace(*brown, t, wo, 20000, 5), lw = sampledFurnace(*light, t, wo, 20000, 5);
  std::printf("hair furnace with absorption: brown %.3f (sampled %.3f), sigma_a 0.05 %.3f (sampled %.3f)\n",
              b, bw, l, lw);
  CHECK(b < 0.9);
  CHECK(bw < 0.9);
  CHECK(l < 0.99);
  CHECK(lw < 0.99);
  CHECK(b < l);
  CHECK(std::abs(b - bw) < 0.03);  // the two estimators agree on the absorbing fibre too
}

// Reciprocity, precisely. The model evaluates A_p and gamma_t from theta_o alone and tilts
// only theta_o (as the paper and pbrt), so S(wo, wi) is not symmetric for arbitrary pairs.
// What is exact: with alpha = 0, for wi on the cones sin(theta_i) = -+ sin(theta_o) (where
// A_p(theta_i) = A_p(theta_o)) and the reverse path's offset -h (seen from wi, the same
// entry point lies on the other side of the axis),
//   S(wo, wi; h) = S(wi, wo; -h),   i.e.  eval(wo, wi) |n . wi| = eval'(wi, wo) |n' . wo|.
// Checked on 400 random pairs (random roughness, melanin, h, azimuth) to 1e-4 relative.
// Measured: 5e-6 at worst. Controls: the same pairs without negating h (measured 1), and
// with alpha = 2 degrees (0.1), miss the tolerance by far. The asymmetry of arbitrary
// pairs is printed, not asserted (median relative difference 0.13).
TEST_CASE("HairBsdf.Reciprocity") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  double worst = 0, worstSameH = 0, worstTilted = 0, generalMedian = 0;
  std::vector<double> general;
  for (int k = 0; k < 400; ++k) {
    double betaM = 0.1 + 0.9 * u(rng), betaN = 0.1 + 0.9 * u(rng);
    double eumelanin = 0.1 + 3 * u(rng), pheomelanin = 2 * u(rng);
    std::string melanin = "\"eumelanin\": " + num(eumelanin) + ", \"pheomelanin\": " + num(pheomelanin);
    auto m = hair(hairJson(betaM, betaN, melanin + ", \"alpha\": 0"));
    auto tilted = hair(hairJson(betaM, betaN, melanin + ", \"alpha\": 2"));
    Vec3f t = randomDirection(rng), wo = randomDirection(rng);
    float h = float(-0.98 + 1.96 * u(rng));
    // wi: the same |sin(theta)| along t, either sign, a random azimuth about t.
    Vec3f e1, e2;
    orthonormalBasis(t, e1, e2);
    float sinO = dot(wo, t), cosO = std::sqrt(std::max(0.0f, 1 - sinO * sinO));
    float phi = float(2 * M_PI * u(rng));
    float sinI = k % 2 ? sinO : -sinO;
    Vec3f wi = normalize(t * sinI + (e1 * std::cos(phi) + e2 * std::sin(phi)) * cosO);
    ShadingContext a = fiberContext(t, wo, h), b = fiberContext(t, wi, -h), bSameH = fiberContext(t, wi, h);
    auto S = [](const Material& mat, const ShadingContext& sc, const Vec3f& w) {
      return mat.eval(sc, w) * std::abs(dot(sc.n, w));
    };
    Color forward = S(*m, a, wi), backward = S(*m, b, wo), backwardSameH = S(*m, bSameH, wo);
    Color tiltedForward = S(*tilted, a, wi), tiltedBackward = S(*tilted, b, wo);
    auto rel = [](const Color& x, const Color& y) {
      double d = 0;
      for (int c = 0; c < 3; ++c)
        d = std::max(d, std::abs(double(x[c]) - y[c]) / std::max(1e-6, double(x[c]) + y[c]));
      return d;
    };
    double r = rel(forward, backward);
    INFO("pair " << k << ": S " << forward.x << " reverse " << backward.x);
    CHECK(r < 1e-4);
    worst = std::max(worst, r);
    worstSameH = std::max(worstSameH, rel(forward, backwardSameH));
    worstTilted = std::max(worstTilted, rel(tiltedForward, tiltedBackward));
    // An arbitrary pair, for the record.
    Vec3f w2 = randomDirection(rng);
    ShadingContext c = fiberContext(t, w2, -h);
    Color g1 = S(*m, a, w2), g2 = S(*m, c, wo);
    if (channelMean(g1) > 1e-3f) general.push_back(rel(g1, g2));
  }
  std::sort(general.begin(), general.end());
  if (!general.empty()) generalMedian = general[general.size() / 2];
  std::printf(
      "hair reciprocity: worst relative %.2g on the symmetric cones; controls: h not negated %.2g, "
      "alpha = 2 degrees %.2g; arbitrary pairs (not reciprocal in this model): median %.2g\n",
      worst, worstSameH, worstTilted, generalMedian);
  CHECK(worstSameH > 1e-2);
  CHECK(worstTilted > 1e-2);
}

namespace {

// Bins over the sphere about the fibre axis t = z: the latitude theta = asin(w.z) times
// the azimuth about z. (Bins in sin(theta) would put the square-root behaviour of
// cos(theta) at the poles inside the quadrature.)
constexpr int kThetaBins = 18, kPhiBins = 36;

int binOf(const Vec3f& w) {
  double theta = std::asin(std::clamp(double(w.z), -1.0, 1.0));
  int i = std::min(kThetaBins - 1, int((theta / M_PI + 0.5) * kThetaBins));
  double phi = std::atan2(w.y, w.x);
  if (phi < 0) phi += 2 * M_PI;
  int j = std::min(kPhiBins - 1, int(phi / (2 * M_PI) * kPhiBins));
  return i * kPhiBins + j;
}

// The expected fraction of each bin: Simpson's rule on pdf cos(theta) over (theta, phi),
// (n + 1) x (n + 1) points.
std::vector<double> binProbabilities(const std::function<double(const Vec3f&)>& pdf, int n = 6) {
  std::vector<double> p(size_t(kThetaBins * kPhiBins));
  for (int i = 0; i < kThetaBins; ++i)
    for (int j = 0; j < kPhiBins; ++j) {
      double t0 = M_PI * (double(i) / kThetaBins - 0.5), t1 = M_PI * (double(i + 1) / kThetaBins - 0.5);
      double p0 = 2 * M_PI * j / kPhiBins, p1 = 2 * M_PI * (j + 1) / kPhiBins;
      double ht = (t1 - t0) / n, hp = (p1 - p0) / n, sum = 0;
      for (int a = 0; a <= n; ++a)
        for (int b = 0; b <= n; ++b) {
          double wa = (a == 0 || a == n) ? 1 : (a % 2 ? 4 : 2), wb = (b == 0 || b == n) ? 1 : (b % 2 ? 4 : 2);
          double theta = t0 + a * ht, phi = p0 + b * hp, c = std::cos(theta);
          if (c <= 0) continue;  // the poles: weight 0
          sum += wa * wb * c *
                 pdf(Vec3f(float(c * std::cos(phi)), float(c * std::sin(phi)), float(std::sin(theta))));
        }
      p[size_t(i * kPhiBins + j)] = sum * ht * hp / 9;
    }
  return p;
}

struct SamplingCase {
  double betaM, betaN;
  float h, thetaODeg;
  const char* extra;
};

}  // namespace

// sample() draws what pdf() says: for five (beta_m, beta_n, h, theta_o, absorption, tilt)
// the directions of 50,000 samples, binned 18 x 36 in (theta, phi) about the fibre,
// against the integral of pdf() over each bin (Simpson, 7 x 7 points): the Wilson-Hilferty
// z of the chi-square is below 4, and pdf() integrates to 1 over the sphere (to 2e-3).
// Measured z: printed per case (-0.8 to 1.3 at this writing). Each sample also has
// weight = eval |n . wi| / pdf(wi) and pdf = pdf(wi) to 1e-4, delta false and transmission
// exactly when wi is below ng. Control: the same samples against the pdf of a material
// whose beta_m is 10% larger give z > 10 (measured 16 to 39); tried by hand, a sample()
// that forgot the cuticle tilt (pdf() kept it) gave z = 6.7 to 108 in all five cases
// (then with 100,000 samples in 24 x 48 bins).
TEST_CASE("HairBsdf.SamplingMatchesPdf") {
  const SamplingCase cases[] = {
      {0.3, 0.3, 0.0f, 20, ""},
      {0.25, 0.5, 0.6f, -40, "\"sigma_a\": [0.2, 0.4, 0.8], \"alpha\": 3"},
      {0.6, 0.25, -0.4f, 70, "\"color\": [0.7, 0.5, 0.3]"},
      {0.5, 0.8, 0.9f, 5, "\"sigma_a\": 0"},
      {0.35, 0.35, -0.95f, -80, "\"eumelanin\": 0.5, \"pheomelanin\": 1"},
  };
  const int samples = 50000;
  for (const SamplingCase& c : cases) {
    auto m = hair(hairJson(c.betaM, c.betaN, c.extra));
    auto wrong = hair(hairJson(c.betaM * 1.1, c.betaN, c.extra));
    Vec3f t(0, 0, 1);
    float th = radians(c.thetaODeg);
    Vec3f wo(std::cos(th) * 0.6f, std::cos(th) * 0.8f, std::sin(th));
    ShadingContext sc = fiberContext(t, wo, c.h);
    std::vector<double> observed(size_t(kThetaBins * kPhiBins) + 1, 0.0);
    double worstWeight = 0, worstPdf = 0;
    int transmissionMismatch = 0, deltas = 0;
    for (int k = 0; k < samples; ++k) {
      SampleStream s(4321, 0, uint32_t(k));
      float uLobe = s.next1D();
      Vec2f u = s.next2D();
      BsdfSample bs;
      if (!m->sample(sc, uLobe, u, bs)) {
        observed.back() += 1;
        continue;
      }
      observed[size_t(binOf(bs.wi))] += 1;
      float pdf = m->pdf(sc, bs.wi);
      Color expected = m->eval(sc, bs.wi) * (std::abs(dot(sc.n, bs.wi)) / pdf);
      for (int ch = 0; ch < 3; ++ch)
        worstWeight = std::max(
            worstWeight, double(std::abs(bs.weight[ch] - expected[ch]) / std::max(1e-6f, expected[ch])));
      worstPdf = std::max(worstPdf, double(std::abs(bs.pdf - pdf) / pdf));
      if (bs.transmission != (dot(bs.wi, sc.ng) < 0)) ++transmissionMismatch;
      if (bs.delta) ++deltas;
    }
    auto chi = [&](const Material& mat, double& integral) {
      std::vector<double> p = binProbabilities([&](const Vec3f& w) { return double(mat.pdf(sc, w)); });
      std::vector<double> expected(observed.size(), 0.0);
      integral = 0;
      for (size_t b = 0; b < p.size(); ++b) {
        expected[b] = p[b] * samples;
        integral += p[b];
      }
      expected.back() = std::max(0.0, 1 - integral) * samples;
      return test::chiSquare(observed, expected);
    };
    double integral, wrongIntegral;
    test::ChiSquare r = chi(*m, integral), control = chi(*wrong, wrongIntegral);
    std::printf(
        "hair chi-square beta_m %.2f beta_n %.2f h %.2f theta_o %.0f: z %.2f (dof %d), pdf integral %.5f; "
        "control z %.3g\n",
        c.betaM, c.betaN, c.h, c.thetaODeg, r.z, r.dof, integral, control.z);
    INFO("beta_m " << c.betaM << " beta_n " << c.betaN << " h " << c.h << " theta_o " << c.thetaODeg);
    CHECK(r.z < 4.0);
    CHECK(std::abs(integral - 1) < 2e-3);
    CHECK(control.z > 10);
    CHECK(worstWeight < 1e-4);
    CHECK(worstPdf < 1e-4);
    CHECK(transmissionMismatch == 0);
    CHECK(deltas == 0);
    CHECK(observed.back() == 0);  // no sample is absorbed
  }
}

// The frame follows the curve's convention for h (curves.h): on a straight round tube
// (test_curves) hit at offset h by a real ray, the reflection R of a strongly absorbing,
// smooth, untilted fibre peaks at the mirror of wo about the tube's true normal at the hit.
// Measured: within 0.5 degree (the scan's step) for h = +-0.49. Control: the same scan with
// uv.y negated peaks near 4 gamma_o away (measured 110 degrees), far outside the 2 degree
// tolerance.
TEST_CASE("HairBsdf.ReflectionAtTheMirrorOfTheTube") {
  auto tube = test::attach(
      R"({"type": "test_curves", "basis": "linear", "points": [-1, 0, 0, 1, 0, 0], "radius": 0.1})");
  auto m = hair(hairJson(0.1, 0.1, "\"sigma_a\": 20, \"alpha\": 0"));
  for (float s : {0.05f, -0.05f}) {
    Vec3f d = normalize(Vec3f(0.3f, 0.2f, -1.0f));
    Vec3f o = Vec3f(0.2f, s, 0) - d * 3.0f;
    Ray ray;
    ray.origin = o;
    ray.direction = d;
    RayHit rh;
    REQUIRE(tube.embree->intersect(ray, rh));
    SurfaceHit hit = tube.shape->surfaceHit(ray, rh);
    ShadingContext sc;
    sc.p = hit.p;
    sc.wo = -d;
    sc.n = sc.ng = faceForward(hit.ng, sc.wo);
    sc.texture.dpdu = hit.dpdu;
    sc.texture.dpdv = hit.dpdv;
    sc.texture.uv = hit.uv;
    Vec3f mirror = sc.n * (2 * dot(sc.n, sc.wo)) - sc.wo;
    auto peak = [&](const ShadingContext& ctx) {
      // Scan the cone of wi with sin(theta_i) = -sin(theta_o) about the tangent.
      Vec3f t = normalize(hit.dpdu), e1, e2;
      orthonormalBasis(t, e1, e2);
      float sinI = -dot(sc.wo, t), cosI = std::sqrt(1 - sinI * sinI);
      Vec3f best;
      float bestValue = -1;
      for (int k = 0; k < 720; ++k) {
        float phi = radians(0.5f * k);
        Vec3f wi = t * sinI + (e1 * std::cos(phi) + e2 * std::sin(phi)) * cosI;
        float value = channelMean(m->eval(ctx, wi)) * std::abs(dot(ctx.n, wi));
        if (value > bestValue) {
          bestValue = value;
          best = wi;
        }
      }
      return best;
    };
    ShadingContext flipped = sc;
    flipped.texture.uv.y = -sc.texture.uv.y;
    float angle = std::acos(std::clamp(dot(peak(sc), mirror), -1.0f, 1.0f)) * 180 / kPi;
    float controlAngle = std::acos(std::clamp(dot(peak(flipped), mirror), -1.0f, 1.0f)) * 180 / kPi;
    std::printf("hair R peak at h %.3f: %.2f degrees from the tube's mirror (control, h negated: %.1f)\n",
                sc.texture.uv.y, angle, controlAngle);
    INFO("h " << sc.texture.uv.y);
    CHECK(std::abs(sc.texture.uv.y) > 0.4f);
    CHECK(std::abs(sc.texture.uv.y) < 0.6f);
    CHECK(angle < 2);
    CHECK(controlAngle > 20);
  }
}

// Degenerate frames give finite values and no NaN: dpdu zero, dpdu along wo, dpdv zero,
// h at the silhouettes (+-1), wo along the tangent. Control: the same evaluations on an
// ordinary frame are positive (so "finite" is not met by returning nothing).
TEST_CASE("HairBsdf.DegenerateFrames") {
  auto m = hair(hairJson(0.3, 0.3));
  Vec3f t(0, 0, 1), wo = normalize(Vec3f(0.3f, 0.5f, 0.4f));
  std::vector<ShadingContext> contexts;
  ShadingContext ordinary = fiberContext(t, wo, 0.3f);
  ShadingContext zeroDpdu = ordinary;
  zeroDpdu.texture.dpdu = Vec3f(0.f);
  ShadingContext zeroBoth = zeroDpdu;
  zeroBoth.texture.dpdv = Vec3f(0.f);
  ShadingContext alongWo = ordinary;
  alongWo.texture.dpdu = wo;
  ShadingContext woAlongT = ordinary;
  woAlongT.wo = t;
  ShadingContext silhouette = fiberContext(t, wo, 1.0f), other = fiberContext(t, wo, -1.0f);
  ShadingContext hOutside = ordinary;
  hOutside.texture.uv.y = 3.0f;
  for (const ShadingContext& sc :
       {ordinary, zeroDpdu, zeroBoth, alongWo, woAlongT, silhouette, other, hOutside}) {
    std::mt19937 rng(3);
    for (int k = 0; k < 200; ++k) {
      Vec3f wi = randomDirection(rng);
      Color f = m->eval(sc, wi);
      float pdf = m->pdf(sc, wi);
      REQUIRE(isFinite(f));
      REQUIRE(std::isfinite(pdf));
      REQUIRE(f.x >= 0);
      REQUIRE(pdf >= 0);
      BsdfSample bs;
      SampleStream s(5, 0, uint32_t(k));
      float ul = s.next1D();
      if (m->sample(sc, ul, s.next2D(), bs)) {
        REQUIRE(isFinite(bs.weight));
        REQUIRE(std::isfinite(bs.pdf));
        REQUIRE(std::abs(length(bs.wi) - 1) < 1e-4f);
      }
    }
  }
  std::mt19937 rng(3);
  double sum = 0;
  for (int k = 0; k < 200; ++k) sum += channelMean(m->eval(ordinary, randomDirection(rng)));
  CHECK(sum > 0);
}

// The keys: out-of-range roughness and two absorptions at once are errors naming the key,
// worded as other materials word them. Controls: the boundary beta = 1 and each
// parameterisation alone build; the three give the colours their parameters say.
TEST_CASE("HairBsdf.KeyErrors") {
  REQUIRE_THROWS_WITH(hair(R"({"type": "hair", "beta_m": 0})"),
                      "test: x.beta_m: expected a number in (0, 1], got 0");
  REQUIRE_THROWS_WITH(hair(R"({"type": "hair", "beta_m": 1.5})"),
                      "test: x.beta_m: expected a number in (0, 1], got 1.5");
  REQUIRE_THROWS_WITH(hair(R"({"type": "hair", "beta_n": -0.1})"),
                      "test: x.beta_n: expected a number in (0, 1], got -0.1");
  REQUIRE_THROWS_WITH(
      hair(R"({"type": "hair", "sigma_a": 0.1, "color": 0.5})"),
      "test: x.color: give one of sigma_a, color, or eumelanin and pheomelanin (the absorption "
      "three ways), not several");
  REQUIRE_THROWS_WITH(
      hair(R"({"type": "hair", "color": 0.5, "pheomelanin": 0.5})"),
      "test: x.pheomelanin: give one of sigma_a, color, or eumelanin and pheomelanin (the absorption "
      "three ways), not several");
  REQUIRE_THROWS_WITH(
      hair(R"({"type": "hair", "eta": 0.9})"),
      "test: x.eta: expected a number greater than 1 (the fibre's index relative to the outside), "
      "got 0.9");
  REQUIRE_THROWS_WITH(hair(R"({"type": "hair", "color": [0.5, 1.2, 0.5]})"),
                      "test: x.color: exceeds 1 in the green channel (1.200000): it is a reflectance");
  REQUIRE_THROWS_WITH(hair(R"({"type": "hair", "alpha": 2, "bump": 1})"), "test: x.bump: unknown key");

  REQUIRE_NOTHROW(hair(R"({"type": "hair", "beta_m": 1, "beta_n": 1})"));
  REQUIRE_NOTHROW(hair(R"({"type": "hair", "eumelanin": 0.2, "pheomelanin": 0.8, "alpha": -3, "eta": 1.4})"));
  auto m = hair(R"({"type": "hair"})");
  REQUIRE(m->fiber);
  REQUIRE(m->usesTextures());
  ShadingContext sc = fiberContext(Vec3f(0, 0, 1), Vec3f(1, 0, 0), 0);
  // The default brown (eumelanin 1.3): darker in blue than in red.
  Color brown = m->diffuse(sc);
  CHECK(brown.x > brown.z);
  // A colour is inverted to sigma_a and back: diffuse() returns it, and sigma_a given as
  // that inversion gives the same colour.
  Color c = hair(R"({"type": "hair", "color": [0.6, 0.35, 0.2], "beta_n": 0.4})")->diffuse(sc);
  CHECK(c.x == Approx(0.6f));
  CHECK(c.z == Approx(0.2f));
  Color white = hair(R"({"type": "hair", "sigma_a": 0})")->diffuse(sc);
  CHECK(white.x == Approx(1.0f));
}

// The colour parameterisation is the paper's inversion: a fibre of `color` c and one of
// sigma_a = (ln c / D(beta_n))^2 scatter the same; the melanin one is the paper's per
// concentration sum. Control: a colour 10% off scatters differently.
TEST_CASE("HairBsdf.Parameterisations") {
  double betaN = 0.4;
  double d = 5.969 - 0.215 * betaN + 2.532 * betaN * betaN - 10.73 * std::pow(betaN, 3) +
             5.574 * std::pow(betaN, 4) + 0.245 * std::pow(betaN, 5);
  auto sig = [&](double c) { return num(std::pow(std::log(c) / d, 2)); };
  auto byColor = hair(hairJson(0.3, betaN, "\"color\": [0.6, 0.35, 0.2]"));
  auto bySigma =
      hair(hairJson(0.3, betaN, "\"sigma_a\": [" + sig(0.6) + ", " + sig(0.35) + ", " + sig(0.2) + "]"));
  auto off = hair(hairJson(0.3, betaN, "\"color\": [0.66, 0.385, 0.22]"));
  auto byMelanin = hair(hairJson(0.3, betaN, "\"eumelanin\": 0.8, \"pheomelanin\": 0.5"));
  auto melaninSigma =
      hair(hairJson(0.3, betaN,
                    "\"sigma_a\": [" + num(0.8 * 0.419 + 0.5 * 0.187) + ", " + num(0.8 * 0.697 + 0.5 * 0.4) +
                        ", " + num(0.8 * 1.37 + 0.5 * 1.05) + "]"));
  std::mt19937 rng(5);
  double worst = 0, worstMelanin = 0, control = 0;
  for (int k = 0; k < 200; ++k) {
    Vec3f wo = randomDirection(rng), wi = randomDirection(rng);
    ShadingContext sc = fiberContext(Vec3f(0, 0, 1), wo, float(-0.9 + 1.8 * (k % 10) / 9.0));
    Color a = byColor->eval(sc, wi), b = bySigma->eval(sc, wi), o = off->eval(sc, wi);
    Color ma = byMelanin->eval(sc, wi), mb = melaninSigma->eval(sc, wi);
    for (int c = 0; c < 3; ++c) {
      double scale = std::max(1e-6f, a[c]);
      worst = std::max(worst, std::abs(double(a[c]) - b[c]) / scale);
      control = std::max(control, std::abs(double(a[c]) - o[c]) / scale);
      worstMelanin = std::max(worstMelanin, std::abs(double(ma[c]) - mb[c]) / std::max(1e-6f, ma[c]));
    }
  }
  CHECK(worst < 1e-4);
  CHECK(worstMelanin < 1e-4);
  CHECK(control > 1e-2);
}

// Through the path integrator: a lossless fibre (test_curves' straight tube) under a
// uniform environment of radiance 1 is seen with radiance 1: every scattering keeps the
// energy, light sampling of the environment and sampling of the fibre (MIS) estimate the
// integral of eval |n . wi|, until the path leaves. Measured over the pixels the tube
// covers fully: 1.002 at this writing (must be within 0.02). Control: the default brown
// fibre under the same light is far darker (0.10).
// Not asserted, and not the material's doing: with max_depth 2 (one scattering) the same
// lossless fibre measured 0.108, not 1. A round curve reports hits from inside, so shadow
// rays and continuations towards wi below the tube's normal (TT, most of TRT) meet the
// tube's own far wall and scatter there again: the energy is kept (hence 1 at depth 16),
// but the transmitted light arrives bounces late and redirected. The model lumps the
// fibre's cross-section into its entry point (pbrt's curves face the ray, so its rays do
// not meet them again): rays leaving a fibre should skip their own curve.
TEST_CASE("HairBsdf.FurnaceUnderPath") {
  auto mean = [](const char* material) {
    std::string text =
        std::string(R"({"camera": {"type": "orthographic", "position": [0, 0, 3], "look_at": [0, 0, 0],
                      "up": [0, 1, 0], "height": 0.5},
          "film": {"width": 16, "height": 16, "spp": 64},
          "integrator": {"type": "path", "max_depth": 16},
          "lights": [{"type": "environment", "radiance": 1}],
          "materials": {"fibre": )") +
        material + R"(},
          "objects": [{"type": "test_curves", "basis": "linear", "points": [-2, 0, 0, 2, 0, 0], "radius": 0.2,
                       "material": "fibre"}]})";
    auto scene = test::scene(text.c_str());
    RenderControl control;
    ImageChannels image = render(*scene, {0, 1}, control).film.resolve(64, scene->film.aovs);  // 64 spp
    size_t channels = image.channelNames.size();
    double sum = 0;
    int count = 0;
    for (size_t p = 0; p < size_t(16 * 16); ++p) {
      if (image.pixels[p * channels + 3] < 1) continue;  // alpha: only pixels wholly on the tube
      sum +=
          (image.pixels[p * channels] + image.pixels[p * channels + 1] + image.pixels[p * channels + 2]) / 3;
      ++count;
    }
    REQUIRE(count > 50);
    return sum / count;
  };
  double lossless = mean(R"({"type": "hair", "sigma_a": 0, "beta_m": 0.3, "beta_n": 0.3})");
  double brown = mean(R"({"type": "hair", "beta_m": 0.3, "beta_n": 0.3})");
  std::printf("hair furnace under path: lossless %.4f, brown (control) %.4f\n", lossless, brown);
  CHECK(std::abs(lossless - 1) < 0.02);
  CHECK(brown < 0.9);
}
