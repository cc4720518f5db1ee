// The path integrator's view of every material: sampling against evaluation.
//
// For each material and several outgoing directions:
//   - chi-square: directions drawn by sample() binned over the sphere (cos(theta) x phi)
//     against the bins' expected counts, the integral of pdf() over each bin (Simpson), with
//     the delta lobes and the rejected samples as two more categories. The statistic is
//     turned into a z-score (Wilson-Hilferty); a correct sampler gives |z| < 4 but for one
//     in 30,000 runs, and the test is deterministic (fixed sample streams).
//   - each smooth sample's weight equals eval() |cos| / pdf();
//   - reciprocity: f(wo, wi) = f(wi, wo) for BRDFs;
//   - energy: the directional albedo (the mean weight) is at most 1, and the quadrature of
//     f cos agrees with the mean weight (the estimator integrates the BRDF it evaluates).
// Controls show that a wrong pdf (scaled by 1.1) or a wrong lobe fails the chi-square.
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <vector>

#include "core/materials/material.h"
#include "core/sampling/distribution.h"
#include "core/sampling/warps.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

ShadingContext contextFor(const Vec3f& wo, bool frontFace = true) {
  ShadingContext sc;
  sc.p = Vec3f(0.f);
  sc.n = sc.ng = Vec3f(0, 0, 1);
  sc.wo = normalize(wo);
  sc.frontFace = frontFace;
  return sc;
}

Vec3f fromAngles(float thetaDeg, float phiDeg) {
  float t = radians(thetaDeg), p = radians(phiDeg);
  return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

std::unique_ptr<Material> material(const char* json) { return test::build<Material>(TypeCategory::Material, test::json(json)); }

struct ChiSquare {
  double z = 0;            // Wilson-Hilferty z-score of the statistic
  int dof = 0;
  double pdfIntegral = 0;  // integral of pdf() over the sphere
  double deltaFraction = 0, failedFraction = 0;
};

constexpr int kThetaBins = 16, kPhiBins = 32;

int binOf(const Vec3f& w) {
  float c = std::clamp(w.z, -1.0f, 1.0f);
  int i = std::min(kThetaBins - 1, int((c + 1) * 0.5f * kThetaBins));
  float phi = std::atan2(w.y, w.x);
  if (phi < 0) phi += 2 * kPi;
  int j = std::min(kPhiBins - 1, int(phi / (2 * kPi) * kPhiBins));
  return i * kPhiBins + j;
}

// Simpson's rule over one bin in (cos theta, phi): the expected probability.
double binIntegral(const std::function<double(const Vec3f&)>& pdf, int i, int j, int n = 24) {
  double c0 = -1 + 2.0 * i / kThetaBins, c1 = -1 + 2.0 * (i + 1) / kThetaBins;
  double p0 = 2 * M_PI * j / kPhiBins, p1 = 2 * M_PI * (j + 1) / kPhiBins;
  double hc = (c1 - c0) / n, hp = (p1 - p0) / n, sum = 0;
  for (int a = 0; a <= n; ++a)
    for (int b = 0; b <= n; ++b) {
      double wa = (a == 0 || a == n) ? 1 : (a % 2 ? 4 : 2), wb = (b == 0 || b == n) ? 1 : (b % 2 ? 4 : 2);
      double c = c0 + a * hc, p = p0 + b * hp, s = std::sqrt(std::max(0.0, 1 - c * c));
      sum += wa * wb * pdf(Vec3f(float(s * std::cos(p)), float(s * std::sin(p)), float(c)));
    }
  return sum * hc * hp / 9;
}

ChiSquare chiSquare(const Material& m, const ShadingContext& sc, int samples,
                    const std::function<double(const Vec3f&)>& pdfOverride = nullptr, double deltaExpected = -1,
                    int quadrature = 24) {
  std::vector<double> observed(kThetaBins * kPhiBins + 2, 0.0), expected(observed.size(), 0.0);
  size_t deltaBin = observed.size() - 2, failedBin = observed.size() - 1;
  for (int k = 0; k < samples; ++k) {
    SampleStream s(1234, 0, uint32_t(k));
    BsdfSample bs;
    float uLobe = s.next1D();
    Vec2f u = s.next2D();
    if (!m.sample(sc, uLobe, u, bs)) observed[failedBin] += 1;
    else if (bs.delta) observed[deltaBin] += 1;
    else observed[size_t(binOf(bs.wi))] += 1;
  }
  auto pdf = pdfOverride ? pdfOverride : [&](const Vec3f& w) { return double(m.pdf(sc, w)); };
  ChiSquare r;
  for (int i = 0; i < kThetaBins; ++i)
    for (int j = 0; j < kPhiBins; ++j) {
      double p = binIntegral(pdf, i, j, quadrature);
      expected[size_t(i * kPhiBins + j)] = p * samples;
      r.pdfIntegral += p;
    }
  r.deltaFraction = observed[deltaBin] / samples;
  r.failedFraction = observed[failedBin] / samples;
  if (deltaExpected < 0) deltaExpected = r.deltaFraction;  // no independent prediction: neutral
  expected[deltaBin] = deltaExpected * samples;
  expected[failedBin] = std::max(0.0, 1 - r.pdfIntegral - deltaExpected) * samples;
  test::ChiSquare chi = test::chiSquare(observed, expected);  // bins under 5 expected pooled
  r.dof = chi.dof;
  r.z = chi.z;
  return r;
}

struct Case {
  const char* name;
  const char* json;
  int quadrature = 24;  // Simpson points per bin side: narrow lobes need more
};

const Case kSmooth[] = {
    {"diffuse", R"({"type":"diffuse","reflectance":[0.8,0.5,0.2]})"},
    {"phong", R"({"type":"phong","kd":0.3,"ks":0.5,"shininess":20})"},
    {"phong_blinn", R"({"type":"phong","kd":0.2,"ks":0.6,"shininess":40,"highlight":"blinn"})"},
    {"phong_kr_kt", R"({"type":"phong","kd":0.2,"ks":0.2,"shininess":10,"kr":0.3,"kt":0.3})"},
    {"cook_torrance", R"({"type":"cook_torrance","kd":0.2,"ks":0.6,"roughness":0.3})"},
    {"cook_torrance_ior", R"({"type":"cook_torrance","kd":0.5,"ior":1.5,"roughness":0.5})"},
    {"conductor_rough", R"({"type":"conductor","eta":[0.2,0.9,1.1],"k":[3.9,2.4,2.2],"roughness":0.3})"},
    {"conductor_very_rough", R"({"type":"conductor","reflectance":1,"roughness":0.9})"},
    {"conductor_glossy", R"({"type":"conductor","reflectance":[0.9,0.6,0.3],"roughness":0.12})", 64},
};

const float kThetas[] = {5.0f, 40.0f, 75.0f, 88.0f};

}  // namespace

TEST_CASE("Bsdf.SamplingMatchesPdfChiSquare") {
  for (const Case& c : kSmooth) {
    auto m = material(c.json);
    for (float theta : kThetas) {
      ShadingContext sc = contextFor(fromAngles(theta, 30));
      ChiSquare r = chiSquare(*m, sc, 100000, nullptr, -1, theta > 80 ? c.quadrature : 24);
      INFO(c.name << " theta_o " << theta << ": z " << r.z << " dof " << r.dof << " pdf integral " << r.pdfIntegral
                  << " delta " << r.deltaFraction << " failed " << r.failedFraction);
      CHECK(r.z < 4.0);
      CHECK(r.pdfIntegral <= 1.0 + 1e-3);
    }
  }
}

TEST_CASE("Bsdf.ChiSquareCatchesWrongPdf") {
  // Controls: the same sampler against a pdf 10% too large in the upper half of the
  // hemisphere, or against the cosine pdf for a Phong lobe, fails.
  auto m = material(kSmooth[1].json);
  ShadingContext sc = contextFor(fromAngles(40, 30));
  ChiSquare wrong = chiSquare(*m, sc, 100000, [&](const Vec3f& w) { return m->pdf(sc, w) * (w.z > 0.5f ? 1.1 : 1.0); });
  CHECK(wrong.z > 10);
  ChiSquare cosine = chiSquare(*m, sc, 100000, [&](const Vec3f& w) { return double(cosineHemispherePdf(w.z)); });
  CHECK(cosine.z > 10);
  auto ggx = material(kSmooth[6].json);
  ChiSquare tooRough = chiSquare(*ggx, sc, 100000, [&](const Vec3f& w) {
    auto other = material(R"({"type":"conductor","reflectance":1,"roughness":0.33})");
    return double(other->pdf(sc, w));
  });
  CHECK(tooRough.z > 6);
}

TEST_CASE("Bsdf.SampleWeightIsEvalCosOverPdf") {
  for (const Case& c : kSmooth) {
    auto m = material(c.json);
    for (float theta : kThetas) {
      ShadingContext sc = contextFor(fromAngles(theta, 110));
      int checked = 0;
      for (int k = 0; k < 2000; ++k) {
        SampleStream s(99, 1, uint32_t(k));
        BsdfSample bs;
        float uLobe = s.next1D();
        if (!m->sample(sc, uLobe, s.next2D(), bs) || bs.delta) continue;
        Color f = m->eval(sc, bs.wi);
        float pdf = m->pdf(sc, bs.wi);
        INFO(c.name << " theta_o " << theta);
        REQUIRE(pdf == Approx(bs.pdf).epsilon(1e-4));
        Color expected = f * (std::abs(bs.wi.z) / pdf);
        for (int i = 0; i < 3; ++i) REQUIRE(bs.weight[i] == Approx(expected[i]).epsilon(1e-3).margin(1e-6));
        ++checked;
      }
      CHECK(checked > 100);
    }
  }
}

TEST_CASE("Bsdf.Reciprocity") {
  for (const Case& c : kSmooth) {
    auto m = material(c.json);
    for (int k = 0; k < 500; ++k) {
      SampleStream s(5, 2, uint32_t(k));
      Vec3f a = squareToCosineHemisphere(s.next2D()), b = squareToCosineHemisphere(s.next2D());
      if (a.z < 1e-3f || b.z < 1e-3f) continue;
      Color fab = m->eval(contextFor(a), normalize(b)), fba = m->eval(contextFor(b), normalize(a));
      INFO(c.name << " pair " << k);
      for (int i = 0; i < 3; ++i) REQUIRE(fab[i] == Approx(fba[i]).epsilon(2e-3).margin(1e-5));
      // brdf() (whitted's function) is the same as eval() (path's) for reflection.
      Color brdf = m->brdf(contextFor(a), normalize(b));
      for (int i = 0; i < 3; ++i) REQUIRE(brdf[i] == Approx(fab[i]).epsilon(1e-6).margin(1e-7));
    }
  }
}

TEST_CASE("Bsdf.EnergyConservation") {
  // The directional albedo E(wo) = integral of f cos over the hemisphere, by quadrature of
  // eval() and by the mean sample weight (including delta lobes): equal, and at most 1.
  for (const Case& c : kSmooth) {
    auto m = material(c.json);
    for (float theta : kThetas) {
      ShadingContext sc = contextFor(fromAngles(theta, 0));
      std::function<double(const Vec3f&)> fcos = [&](const Vec3f& w) {
        return w.z > 0 ? double(channelMean(m->eval(sc, w))) * w.z : 0.0;
      };
      double quadrature = 0;
      for (int i = kThetaBins / 2; i < kThetaBins; ++i)
        for (int j = 0; j < kPhiBins; ++j) quadrature += binIntegral(fcos, i, j, 32);
      double sum = 0, sum2 = 0, deltaSum = 0;
      const int n = 200000;
      for (int k = 0; k < n; ++k) {
        SampleStream s(77, 3, uint32_t(k));
        BsdfSample bs;
        float uLobe = s.next1D();
        if (!m->sample(sc, uLobe, s.next2D(), bs)) continue;
        double w = channelMean(bs.weight);
        if (bs.delta) deltaSum += w;
        else sum += w, sum2 += w * w;
      }
      double mean = sum / n, stderr_ = std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n);
      INFO(c.name << " theta_o " << theta << ": quadrature " << quadrature << " sampled " << mean << " +- " << stderr_
                  << " delta " << deltaSum / n);
      CHECK(std::abs(mean - quadrature) < 5 * stderr_ + 2e-3 * quadrature + 1e-4);
      CHECK(quadrature + deltaSum / n <= 1.0 + 5 * stderr_ + 1e-3);
    }
  }
}

TEST_CASE("Bsdf.DielectricFresnelAndSnell") {
  auto glass = material(R"({"type":"dielectric","ior":1.5})");
  for (float theta : {0.0f, 30.0f, 60.0f, 85.0f}) {
    for (bool entering : {true, false}) {
      ShadingContext sc = contextFor(fromAngles(theta, 45), entering);
      float eta = entering ? 1.5f : 1 / 1.5f;
      float f = fresnelDielectric(std::cos(radians(theta)), eta);
      int reflected = 0;
      const int n = 100000;
      for (int k = 0; k < n; ++k) {
        SampleStream s(3, 4, uint32_t(k));
        BsdfSample bs;
        float uLobe = s.next1D();
        REQUIRE(glass->sample(sc, uLobe, s.next2D(), bs));
        REQUIRE(bs.delta);
        if (!bs.transmission) {
          ++reflected;
          REQUIRE(length(bs.wi - Vec3f(-sc.wo.x, -sc.wo.y, sc.wo.z)) < 1e-5f);
          REQUIRE(bs.weight.x == 1.0f);
        } else {
          // Snell: sin(theta_t) = sin(theta_i) / eta, on the far side; radiance / eta^2.
          float sinI = std::sqrt(1 - sc.wo.z * sc.wo.z), sinT = std::sqrt(1 - bs.wi.z * bs.wi.z);
          REQUIRE(bs.wi.z < 0);
          REQUIRE(sinT == Approx(sinI / eta).margin(1e-5));
          REQUIRE(bs.weight.x == Approx(1 / (eta * eta)));
        }
      }
      double p = double(reflected) / n, sigma = std::sqrt(std::max(f * (1 - f), 1e-6f) / n);
      INFO("theta " << theta << (entering ? " entering" : " leaving") << ": F " << f << " observed " << p);
      CHECK(std::abs(p - f) < 5 * sigma + 1e-6);
    }
  }
  // Total internal reflection beyond the critical angle (41.8 degrees from inside).
  ShadingContext inside = contextFor(fromAngles(50, 0), false);
  for (int k = 0; k < 100; ++k) {
    SampleStream s(3, 5, uint32_t(k));
    BsdfSample bs;
    float uLobe = s.next1D();
    REQUIRE(glass->sample(inside, uLobe, s.next2D(), bs));
    REQUIRE_FALSE(bs.transmission);
  }
  // whitted's per-hit weights are F and 1 - F.
  Color kr, kt;
  ShadingContext sc = contextFor(fromAngles(60, 0), true);
  glass->whittedWeights(sc, kr, kt);
  REQUIRE(kr.x == Approx(fresnelDielectric(0.5f, 1.5f)));
  REQUIRE(kt.x == Approx(1 - kr.x));
}

TEST_CASE("Bsdf.ConductorFresnel") {
  // With k = 0 the conductor formula is the dielectric one; at normal incidence it is
  // ((n - 1)^2 + k^2) / ((n + 1)^2 + k^2).
  for (float c : {1.0f, 0.8f, 0.5f, 0.2f, 0.05f}) {
    Color f = fresnelConductor(c, Color(1.5f), Color(0.f));
    REQUIRE(f.x == Approx(fresnelDielectric(c, 1.5f)).epsilon(1e-4));
  }
  Color eta(0.2f, 0.9f, 1.1f), k(3.9f, 2.4f, 2.2f);
  Color f0 = fresnelConductor(1.0f, eta, k);
  for (int i = 0; i < 3; ++i) {
    float expected = ((eta[i] - 1) * (eta[i] - 1) + k[i] * k[i]) / ((eta[i] + 1) * (eta[i] + 1) + k[i] * k[i]);
    REQUIRE(f0[i] == Approx(expected).epsilon(1e-4));
  }
  REQUIRE(fresnelConductor(0.0f, eta, k).x == Approx(1.0f).margin(1e-4));
  // A smooth conductor is a mirror of weight F(cos); whitted's kr is the same F.
  auto metal = material(R"({"type":"conductor","eta":[0.2,0.9,1.1],"k":[3.9,2.4,2.2]})");
  ShadingContext sc = contextFor(fromAngles(60, 20));
  BsdfSample bs;
  REQUIRE(metal->sample(sc, 0.5f, {0.3f, 0.7f}, bs));
  REQUIRE(bs.delta);
  Color expected = fresnelConductor(0.5f, eta, k);
  for (int i = 0; i < 3; ++i) REQUIRE(bs.weight[i] == Approx(expected[i]).epsilon(1e-4));
  Color kr, kt;
  metal->whittedWeights(sc, kr, kt);
  REQUIRE(kr.y == Approx(expected.y).epsilon(1e-4));
  REQUIRE(isBlack(kt));
  REQUIRE(isBlack(metal->eval(sc, Vec3f(0, 0, 1))));
}

TEST_CASE("Bsdf.PhongPathLobesInProportion") {
  // kd 0.2, ks 0.2, kr 0.3, kt 0.3: a delta lobe 60% of the time, and the mirror lobe's
  // weight is kr / 0.3 = 1 (no Fresnel).
  auto m = material(kSmooth[3].json);
  ShadingContext sc = contextFor(fromAngles(30, 0));
  int mirror = 0, transmit = 0;
  const int n = 100000;
  for (int k = 0; k < n; ++k) {
    SampleStream s(8, 0, uint32_t(k));
    BsdfSample bs;
    float uLobe = s.next1D();
    if (!m->sample(sc, uLobe, s.next2D(), bs) || !bs.delta) continue;
    REQUIRE(bs.weight.x == Approx(1.0f));
    (bs.transmission ? transmit : mirror) += 1;
  }
  CHECK(std::abs(mirror / double(n) - 0.3) < 0.01);
  CHECK(std::abs(transmit / double(n) - 0.3) < 0.01);
}

TEST_CASE("Distribution2D.SamplesItsPdf") {
  // A 2D function with a zero region: samples never land there, and the histogram follows f.
  const int nu = 8, nv = 4;
  float f[nu * nv];
  for (int v = 0; v < nv; ++v)
    for (int u = 0; u < nu; ++u) f[v * nu + u] = (u == 3) ? 0.0f : float(1 + u + 2 * v);
  Distribution2D d(f, nu, nv);
  std::vector<int> count(nu * nv, 0);
  const int n = 200000;
  double sumF = 0;
  for (float x : f) sumF += x;
  for (int k = 0; k < n; ++k) {
    SampleStream s(1, 2, uint32_t(k));
    float pdf;
    Vec2f p = d.sample(s.next2D(), pdf);
    int u = std::min(nu - 1, int(p.x * nu)), v = std::min(nv - 1, int(p.y * nv));
    REQUIRE(pdf == Approx(d.pdf(p)).epsilon(1e-5));
    REQUIRE(pdf == Approx(f[v * nu + u] / (sumF / (nu * nv))).epsilon(1e-4));
    ++count[v * nu + u];
  }
  for (int i = 0; i < nu * nv; ++i) {
    double expected = n * f[i] / sumF;
    CHECK(std::abs(count[i] - expected) < 5 * std::sqrt(expected) + 1);
  }
}
