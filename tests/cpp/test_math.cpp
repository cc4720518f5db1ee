// Math: vectors, transforms, the stable quadratic, floating-point error tools, optics.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "core/math/float_error.h"
#include "core/math/optics.h"
#include "core/math/quadratic.h"
#include "core/math/transform.h"

using namespace lancer;

TEST_CASE("Vec3.CrossIsRightHanded") {
  Vec3f z = cross(Vec3f(1, 0, 0), Vec3f(0, 1, 0));
  REQUIRE(z == Vec3f(0, 0, 1));
  REQUIRE(dot(Vec3f(1, 2, 3), Vec3f(4, 5, 6)) == 32);
  REQUIRE(length(Vec3f(3, 4, 0)) == 5);
}

TEST_CASE("Vec3.OrthonormalBasis") {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int i = 0; i < 1000; ++i) {
    Vec3f n = normalize(Vec3f{u(rng), u(rng), u(rng)});
    Vec3f s, t;
    orthonormalBasis(n, s, t);
    REQUIRE(std::abs(dot(n, s)) < 1e-6f);
    REQUIRE(std::abs(dot(n, t)) < 1e-6f);
    REQUIRE(std::abs(dot(s, t)) < 1e-6f);
    REQUIRE(length(s) == Approx(1).margin(1e-6));
    REQUIRE(length(cross(s, t) - n) < 1e-5f);
  }
}

TEST_CASE("Transform.RotateIsRightHanded") {
  // 90 degrees about +y takes +x to -z and +z to +x.
  Transform r = Transform::rotate({0, 1, 0}, 90);
  Vec3d x = r.point(Vec3d(1, 0, 0));
  REQUIRE(x.x == Approx(0).margin(1e-15));
  REQUIRE(x.z == Approx(-1));
  Vec3d z = r.point(Vec3d(0, 0, 1));
  REQUIRE(z.x == Approx(1));
}

TEST_CASE("Transform.ComposesInListOrder") {
  // (T * S) applies S first: scale 2 then translate by 1 maps 1 to 3.
  Transform t = Transform::translate({1, 0, 0}) * Transform::scale({2, 2, 2});
  REQUIRE(t.point(Vec3d(1, 0, 0)).x == Approx(3));
}

TEST_CASE("Transform.InverseAndNormals") {
  Transform m =
      Transform::translate({1, 2, 3}) * Transform::rotate({1, 1, 0}, 33) * Transform::scale({1, 4, 0.5});
  Transform inv = m.inverse();
  Vec3d p{0.3, -2, 7};
  Vec3d back = inv.point(m.point(p));
  REQUIRE(length(back - p) < 1e-12);
  // A normal stays perpendicular to transformed tangents under non-uniform scale.
  Vec3d n = normalize(Vec3d(1, 1, 1));
  Vec3d t1 = cross(n, Vec3d(0, 0, 1)), t2 = cross(n, t1);
  Vec3d nn = m.normal(n);
  REQUIRE(std::abs(dot(nn, m.vector(t1))) < 1e-12);
  REQUIRE(std::abs(dot(nn, m.vector(t2))) < 1e-12);
  REQUIRE(m.determinant() == Approx(2.0));
  REQUIRE_FALSE(m.isSimilarity());
  double s = 0;
  REQUIRE((Transform::rotate({0, 0, 1}, 20) * Transform::scale({3, 3, 3})).isSimilarity(&s));
  REQUIRE(s == Approx(3));
}

TEST_CASE("Quadratic.StableAgainstCancellation") {
  // x^2 - 1e8 x + 1 = 0: roots 1e-8 and 1e8. The textbook formula computes the small
  // root as (1e8 - sqrt(1e16 - 4)) / 2, where the subtraction cancels every digit in float.
  float t0, t1;
  REQUIRE(solveQuadratic(1.0f, -1e8f, 1.0f, t0, t1));
  REQUIRE(t0 == Approx(1e-8).epsilon(1e-6));
  REQUIRE(t1 == Approx(1e8).epsilon(1e-6));
  float naive = (1e8f - std::sqrt(1e16f - 4.0f)) / 2.0f;
  REQUIRE(std::abs(naive - 1e-8f) / 1e-8f > 0.5f);  // the control: the naive root is wrong
  double d0, d1;
  REQUIRE(solveQuadratic(2.0, -4.0, -6.0, d0, d1));  // 2(x - 3)(x + 1)
  REQUIRE(d0 == Approx(-1));
  REQUIRE(d1 == Approx(3));
}

TEST_CASE("Quadratic.TangentAndMiss") {
  double t0, t1;
  // (x - 1/3)^2 = x^2 - 2/3 x + 1/9: the discriminant rounds to a tiny non-zero value.
  REQUIRE(solveQuadratic(1.0, -2.0 / 3.0, 1.0 / 9.0, t0, t1));
  REQUIRE(t0 == Approx(1.0 / 3.0).epsilon(1e-7));
  REQUIRE(t1 == Approx(1.0 / 3.0).epsilon(1e-7));
  REQUIRE_FALSE(solveQuadratic(1.0, 0.0, 1.0, t0, t1));          // x^2 + 1
  REQUIRE_FALSE(solveQuadratic(1.0, -2.0, 1.0 + 1e-6, t0, t1));  // misses by more than rounding
  REQUIRE(solveQuadratic(0.0, 2.0, -4.0, t0, t1));               // linear
  REQUIRE(t0 == 2.0);
}

TEST_CASE("FloatError.NextFloatAndGamma") {
  REQUIRE(nextFloatUp(1.0f) == std::nextafter(1.0f, 2.0f));
  REQUIRE(nextFloatDown(1.0f) == std::nextafter(1.0f, 0.0f));
  REQUIRE(nextFloatUp(-0.0f) > 0.0f);
  REQUIRE(nextFloatDown(0.0f) < 0.0f);
  REQUIRE(gamma(3) > 3 * kMachineEpsilon);
  REQUIRE(gamma(3) < 3.01f * kMachineEpsilon);
}

TEST_CASE("FloatError.OffsetIsOnTheLeavingSide") {
  Vec3f p(1e4f, 2.0f, -3.0f), err = abs(p) * gamma(7), n(0, 1, 0);
  Vec3f up = offsetRayOrigin(p, err, n, Vec3f(0.3f, 1, 0));
  Vec3f down = offsetRayOrigin(p, err, n, Vec3f(0.3f, -1, 0));
  REQUIRE(up.y > p.y + err.y);
  REQUIRE(down.y < p.y - err.y);
  REQUIRE(up.x == p.x);
  // Bounded: a few ulps of the hit's magnitude, not a fixed epsilon.
  REQUIRE(up.y - p.y < 1e-3f);
}

TEST_CASE("Optics.SnellDescartes") {
  Vec3f n(0, 0, 1);
  for (float degrees : {0.0f, 10.0f, 30.0f, 60.0f, 89.0f}) {
    float theta = radians(degrees);
    Vec3f wo(std::sin(theta), 0, std::cos(theta));
    Vec3f wt;
    REQUIRE(refractDirection(wo, n, 1 / 1.5f, wt));
    REQUIRE(length(wt) == Approx(1).margin(1e-6));
    REQUIRE(wt.z < 0);  // crosses the surface
    // sin(theta_i) = n sin(theta_t), and the transmitted ray stays in the plane of incidence.
    float sinT = std::sqrt(wt.x * wt.x + wt.y * wt.y);
    REQUIRE(std::sin(theta) == Approx(1.5f * sinT).margin(1e-6));
    REQUIRE(wt.y == 0);
    REQUIRE(wt.x <= 0);  // continues on the far side of the normal
    Vec3f wr = reflectDirection(wo, n);
    REQUIRE(wr.z == Approx(wo.z));  // r = i
    REQUIRE(wr.x == Approx(-wo.x));
  }
}

TEST_CASE("Optics.TotalInternalReflection") {
  // Leaving glass (eta = 1.5): the critical angle is asin(1 / 1.5) = 41.81 degrees.
  Vec3f n(0, 0, 1), wt;
  double critical = std::asin(1 / 1.5) * 180 / M_PI;
  auto dir = [](double deg) {
    return Vec3f(float(std::sin(deg * M_PI / 180)), 0, float(std::cos(deg * M_PI / 180)));
  };
  REQUIRE(refractDirection(dir(critical - 0.01), n, 1.5f, wt));
  REQUIRE_FALSE(refractDirection(dir(critical + 0.01), n, 1.5f, wt));
  REQUIRE_FALSE(refractDirection(dir(80), n, 1.5f, wt));
}
