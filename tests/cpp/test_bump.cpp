// Blinn's bump mapping (seed 3.6.3): the perturbed normal M = N + D of the formula
// against the normal of the displaced surface Q = P + F n, differentiated numerically.
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>

#include "core/integrators/shading.h"
#include "core/materials/bump.h"
#include "core/textures/noise.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

using Surface = std::function<Vec3d(double u, double v)>;

// A height field of (u,v) with its exact derivatives.
struct Height {
  double amplitude, fu, fv;
  double F(double u, double v) const {
    return amplitude * std::sin(2 * M_PI * fu * u) * std::sin(2 * M_PI * fv * v);
  }
  double Fu(double u, double v) const {
    return amplitude * 2 * M_PI * fu * std::cos(2 * M_PI * fu * u) * std::sin(2 * M_PI * fv * v);
  }
  double Fv(double u, double v) const {
    return amplitude * 2 * M_PI * fv * std::sin(2 * M_PI * fu * u) * std::cos(2 * M_PI * fv * v);
  }
};

Vec3d partial(const Surface& P, double u, double v, int which, double h = 1e-5) {
  return which == 0 ? (P(u + h, v) - P(u - h, v)) / (2 * h) : (P(u, v + h) - P(u, v - h)) / (2 * h);
}

// The outward unit normal of the displaced surface, by central differences in double.
Vec3d displacedNormal(const Surface& P, const Height& height, const Vec3d& outwardAt, double u, double v) {
  auto normalAt = [&](double a, double b) {
    Vec3d n = normalize(cross(partial(P, a, b, 0), partial(P, a, b, 1)));
    return dot(n, outwardAt) < 0 ? -n : n;
  };
  Surface Q = [&](double a, double b) { return P(a, b) + normalAt(a, b) * height.F(a, b); };
  Vec3d m = normalize(cross(partial(Q, u, v, 0), partial(Q, u, v, 1)));
  return dot(m, outwardAt) < 0 ? -m : m;
}

// The angle in radians between the formula's normal and the displaced surface's.
double formulaError(const Surface& P, const Height& height, double u, double v, const Vec3d& outward,
                    float dSign = 1) {
  Vec3d pu = partial(P, u, v, 0), pv = partial(P, u, v, 1);
  Vec3d n = normalize(cross(pu, pv));
  if (dot(n, outward) < 0) n = -n;
  Vec3f m = blinnPerturbedNormal(Vec3f(pu), Vec3f(pv), Vec3f(n), float(height.Fu(u, v)) * dSign,
                                 float(height.Fv(u, v)) * dSign);
  Vec3d expected = displacedNormal(P, height, n, u, v);
  double c = std::clamp(dot(normalize(Vec3d(m)), expected), -1.0, 1.0);
  return std::acos(c);
}

}  // namespace

TEST_CASE("Bump.BlinnFormulaIsExactOnAPlane") {
  // On a plane n'_u = n'_v = 0, so the neglected F n' terms vanish: M is the exact normal.
  Surface plane = [](double u, double v) { return Vec3d(2 * u, 0.5 * u + 3 * v, 0.2 * v); };
  Height height{0.05, 2, 3};
  double worst = 0, worstFlipped = 0;
  for (double u = 0.05; u < 1; u += 0.1)
    for (double v = 0.05; v < 1; v += 0.1) {
      worst = std::max(worst, formulaError(plane, height, u, v, {0, -0.2, 1}));
      worstFlipped = std::max(worstFlipped, formulaError(plane, height, u, v, {0, -0.2, 1}, -1));
    }
  CHECK(worst < 2e-4);
  // Control: the opposite sign of D gives a visibly different normal.
  CHECK(worstFlipped > 0.1);
}

TEST_CASE("Bump.BlinnFormulaOnASphereErrsByTheNeglectedCurvatureTerm") {
  // u azimuth, v from the south pole: the neglected terms are O(F / R).
  const double R = 2;
  Surface sphere = [R](double u, double v) {
    double phi = 2 * M_PI * u, theta = M_PI * (1 - v);
    return Vec3d(R * std::sin(theta) * std::cos(phi), R * std::cos(theta),
                 -R * std::sin(theta) * std::sin(phi));
  };
  auto worstError = [&](double amplitude) {
    Height height{amplitude, 3, 2};
    double worst = 0;
    for (double u = 0.03; u < 1; u += 0.07)
      for (double v = 0.15; v < 0.86; v += 0.07) {
        Vec3d out = sphere(u, v);
        worst = std::max(worst, formulaError(sphere, height, u, v, out));
      }
    return worst;
  };
  double small = worstError(1e-3 * R), large = worstError(5e-2 * R);
  INFO("worst angle error: F/R 1e-3 -> " << small << " rad, F/R 5e-2 -> " << large << " rad");
  CHECK(small < 2e-3);
  // The error grows with F / R, as the dropped F n'_u, F n'_v terms say it should.
  CHECK(large > 10 * small);
}

TEST_CASE("Bump.LeftHandedParameterisationPerturbsTheSameWay") {
  // Swapping u and v flips P'_u x P'_v; the outward result must not change.
  Vec3f pu{1, 0, 0}, pv{0, 1, 0}, n{0, 0, 1};
  Vec3f a = normalize(blinnPerturbedNormal(pu, pv, n, 0.3f, -0.2f));
  Vec3f b = normalize(blinnPerturbedNormal(pv, pu, n, -0.2f, 0.3f));
  CHECK(a.x == Approx(b.x).margin(1e-6));
  CHECK(a.y == Approx(b.y).margin(1e-6));
  CHECK(a.z == Approx(b.z).margin(1e-6));
  // Height rising along +u tilts the normal towards -u.
  CHECK(a.x < 0);
  CHECK(a.y > 0);
}

TEST_CASE("Bump.KeepReflectionAboveBendsOnlyWhatItMust") {
  Vec3f ng{0, 0, 1};
  Vec3f wo = normalize(Vec3f(1, 0, 0.2f));
  // A perturbed normal tilted far away from the eye: its mirror of wo points below.
  Vec3f ns = normalize(Vec3f(-0.8f, 0, 0.6f));
  auto elevation = [&](const Vec3f& n) { return dot(ng, n * (2 * dot(wo, n)) - wo); };
  REQUIRE(elevation(ns) < 0);
  Vec3f fixed = keepReflectionAbove(ns, ng, wo);
  CHECK(elevation(fixed) >= 0.01f - 1e-4f);
  CHECK(elevation(fixed) < 0.02f);  // bent just far enough
  // A normal that is fine stays as it is.
  Vec3f good = normalize(Vec3f(0.1f, 0, 1));
  Vec3f same = keepReflectionAbove(good, ng, wo);
  CHECK(same.x == good.x);
  CHECK(same.z == good.z);
}

TEST_CASE("Bump.ShadowingHidesThePerturbedTerminator") {
  ShadingContext sc;
  sc.ng = {0, 0, 1};
  sc.n = normalize(Vec3f(0.5f, 0, 1));
  sc.bumped = sc.terminatorShadowing = true;
  // Light grazing the geometric surface from the side the bump leans to: faded to 0.
  Vec3f grazing = normalize(Vec3f(1, 0, 0.01f));
  CHECK(bumpShadowing(sc, grazing) < 0.05f);
  // Light along ng: untouched.
  CHECK(bumpShadowing(sc, {0, 0, 1}) == Approx(1.0f));
  // Continuous in between and never above 1.
  float previous = 0;
  for (int i = 1; i <= 100; ++i) {
    float a = float(i) / 100 * float(M_PI) / 2;
    float s = bumpShadowing(sc, {std::cos(a), 0, std::sin(a)});
    CHECK(s <= 1.0f);
    CHECK(s >= previous - 1e-6f);
    previous = s;
  }
  sc.terminatorShadowing = false;
  CHECK(bumpShadowing(sc, grazing) == 1.0f);
}

TEST_CASE("Bump.SolidTextureHeightFollowsItsGradientAlongTheSurface") {
  // A solid texture's height differentiated by bump's central differences, which move p
  // and objectP along P'_u, P'_v, equals its 3D gradient projected on the tangents:
  // F_u = scale * grad(t) . toObject(P'_u), with t = 0.5 + 0.5 perlin(4 P) for "noise".
  auto texture = test::build<Texture>(TypeCategory::Texture,
                                      test::json(R"({"type": "noise", "scale": 4, "space": "object"})"));
  Linear3 toObject;  // object = world scaled by 1/2 along x: toObject = diag(0.5, 1, 1)
  toObject.m[0] = 0.5f;
  const float heightScale = 0.05f;
  // withMap false is the control: differences that ignore the object's transform.
  auto worstError = [&](bool withMap) {
    double worst = 0;
    for (int k = 0; k < 50; ++k) {
      TextureQuery q;
      q.p = {0.37f * k - 3.1f, 0.25f * (k % 7), 0.11f * k};
      q.objectP = toObject(q.p);
      q.dpdu = {1.5f, 0.2f * (k % 3), 0};
      q.dpdv = {0, 0.3f, 2.0f};
      q.n = normalize(cross(q.dpdu, q.dpdv));
      q.toObject = withMap ? &toObject : nullptr;
      float dFdu, dFdv;
      heightDerivatives(*texture, heightScale, q, dFdu, dFdv);
      Vec3f gradient;
      noise::perlin(q.objectP * 4.0f, gradient);
      Vec3f gradT = gradient * (0.5f * 4.0f);  // d t / d objectP
      float expectU = heightScale * dot(gradT, toObject(q.dpdu));
      float expectV = heightScale * dot(gradT, toObject(q.dpdv));
      float size = heightScale * 0.5f * 4.0f * 3.0f;  // a bound on |F_u| for scale
      worst =
          std::max({worst, double(std::abs(dFdu - expectU) / size), double(std::abs(dFdv - expectV) / size)});
    }
    return worst;
  };
  double worst = worstError(true), control = worstError(false);
  INFO("worst error relative to the derivatives' scale: " << worst << "; without the object map " << control);
  CHECK(worst < 2e-3);
  CHECK(control > 0.05);
}
