// Plugin implicit: sphere tracing of expressions and blobs against analytic surfaces,
// the tolerance knob, parse errors (exact messages), the expression language's
// precedence seen through geometry, normals by automatic differentiation, tangent rays,
// spawned rays, and the Solid view. The accuracy of a hit is the shape's tolerance: each
// check states it in those terms (a hit lies within tolerance / 2 of the true crossing
// along the ray); Embree-path checks add a few float ulps of t.
#include <catch2/catch.hpp>
#include <random>
#include <sstream>

#include "core/geometry/solid.h"
#include "core/math/float_error.h"
#include "core/math/optics.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using Built = test::AttachedShape;
using test::attach;

std::string expression(const std::string& e, double half, const std::string& extra = "") {
  std::ostringstream s;
  s.precision(17);
  s << "{\"type\":\"implicit\",\"expression\":\"" << e << "\",\"bounds\":{\"min\":[" << -half << "," << -half
    << "," << -half << "],\"max\":[" << half << "," << half << "," << half << "]}" << extra << "}";
  return s.str();
}

std::vector<Crossing> crossingsOf(const Built& b, Vec3d o, Vec3d d) {
  std::vector<Crossing> out;
  REQUIRE(b.shape->solid());
  b.shape->solid()->crossings(o, d, 0, kInf, out);
  return out;
}

using test::Hit;

Hit trace(const Built& b, Vec3f o, Vec3f d) {
  return test::trace(
      *b.embree, [&](uint32_t) -> const Shape& { return *b.shape; }, o, d, 0, kCameraRayMask);
}

// The entry of a ray into the sphere |p - c| = radius (d unit), or -1.
double sphereEntry(Vec3d o, Vec3d d, Vec3d c, double radius) {
  Vec3d oc = o - c;
  double b = dot(oc, d), disc = b * b - (dot(oc, oc) - radius * radius);
  return disc < 0 ? -1 : -b - std::sqrt(disc);
}

double angleBetween(Vec3d a, Vec3d b) {
  return std::atan2(length(cross(a, b)), dot(a, b));
}

// Wyvill's C(q), q = r^2 / R^2, and the q in [0, 1] where C(q) = level (C decreases).
double wyvill(double q) {
  return q >= 1 ? 0 : 1 + q * (-22.0 / 9 + q * (17.0 / 9 - q * 4.0 / 9));
}
double wyvillLevel(double level) {
  double lo = 0, hi = 1;
  for (int i = 0; i < 200; ++i) (wyvill(0.5 * (lo + hi)) > level ? lo : hi) = 0.5 * (lo + hi);
  return 0.5 * (lo + hi);
}

// The largest |t - t_sphere| over random rays at the unit sphere (double, Solid path).
double worstSphereError(const Built& b, int rays, int seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-1, 1);
  double worst = 0;
  for (int i = 0; i < rays; ++i) {
    Vec3d o = normalize(Vec3d{uni(rng), uni(rng), uni(rng)}) * 3.0;
    Vec3d d = normalize(Vec3d{uni(rng), uni(rng), uni(rng)} * 0.7 - o);
    double t = sphereEntry(o, d, {0, 0, 0}, 1);
    std::vector<Crossing> c = crossingsOf(b, o, d);
    if (t < 0) continue;
    REQUIRE(c.size() == 2);
    REQUIRE(c[0].entering);
    REQUIRE_FALSE(c[1].entering);
    worst = std::max(worst, std::abs(c[0].t - t));
  }
  return worst;
}

}  // namespace

TEST_CASE("Implicit.SphereExpressionAgainstTheSphere", "[implicit]") {
  // A true distance (lipschitz 1) and the polynomial form with an estimated bound: both
  // within tolerance / 2 of the analytic entry along the ray, normals (grad F by dual
  // numbers at the hit) within tolerance of the radial direction.
  for (const char* e : {"sqrt(x*x + y*y + z*z) - 1", "x*x + y*y + z*z - 1"}) {
    double tol = 1e-5;
    std::string extra = std::string(e).rfind("sqrt", 0) == 0 ? ",\"lipschitz\":1" : "";
    Built b = attach(expression(e, 1.2, ",\"tolerance\":1e-5" + extra));
    REQUIRE(worstSphereError(b, 500, 1) <= tol / 2);
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> uni(-1, 1);
    int hits = 0;
    for (int i = 0; i < 500; ++i) {
      Vec3d o = normalize(Vec3d{uni(rng), uni(rng), uni(rng)}) * 3.0;
      Vec3d d = normalize(Vec3d{uni(rng), uni(rng), uni(rng)} * 0.7 - o);
      double t = sphereEntry(Vec3d(Vec3f(o)), Vec3d(Vec3f(d)), {0, 0, 0}, 1);
      Hit h = trace(b, Vec3f(o), Vec3f(d));
      REQUIRE(h.hit == (t > 0));
      if (!h.hit) continue;
      ++hits;
      REQUIRE(std::abs(h.t - t) <= tol / 2 + 4 * 6e-8 * t);
      REQUIRE(angleBetween(Vec3d(h.s.ng), Vec3d(h.s.p)) < tol);
      REQUIRE(isFinite(h.s.pError));
    }
    REQUIRE(hits > 200);
  }
}

TEST_CASE("Implicit.ToleranceIsTheAccuracyKnob", "[implicit]") {
  // The same rays at five tolerances: the worst error is below tolerance / 2 and falls
  // with it, for a true distance and for a polynomial field (x^2 + y^2 + z^2 - 1, L = 4).
  for (const char* e : {"sqrt(x*x + y*y + z*z) - 1", "x*x + y*y + z*z - 1"}) {
    double previous = kInf;
    for (double tol : {1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
      std::ostringstream extra;
      extra << ",\"lipschitz\":4,\"tolerance\":" << tol;
      Built b = attach(expression(e, 1.2, extra.str()));
      double worst = worstSphereError(b, 300, 3);
      INFO(e << ": tolerance " << tol << ", worst error " << worst);
      REQUIRE(worst <= tol / 2);
      REQUIRE(worst < previous);
      previous = worst;
    }
  }
}

TEST_CASE("Implicit.BlobsSymmetricCase", "[implicit]") {
  // One blob of radius R, strength 1, threshold 1/2 is the sphere of radius R / 2 (C(1/4) = 1/2).
  double tol = 1e-6;
  Built one = attach(R"({"type":"implicit","tolerance":1e-6,"blobs":[{"center":[0,0,0],"radius":2}]})");
  REQUIRE(wyvill(0.25) == Approx(0.5).epsilon(1e-15));
  REQUIRE(worstSphereError(one, 300, 4) <= tol / 2);
  // Two equal blobs at x = -+1/2 (radius 1): the surface is symmetric in x, y and z. On the
  // x axis beyond a centre only the nearer blob reaches (|x + 1/2| >= 1), so the surface is
  // at x = 1/2 + sqrt(q) with C(q) = threshold; at the neck (x = 0) both blobs contribute
  // equally: 2 C(1/4 + y^2) = threshold, y = sqrt(q' - 1/4) with C(q') = threshold / 2.
  for (double threshold : {0.2, 0.5}) {
    std::ostringstream json;
    json << R"({"type":"implicit","tolerance":1e-6,"threshold":)" << threshold
         << R"(,"blobs":[{"center":[-0.5,0,0],"radius":1},{"center":[0.5,0,0],"radius":1,"strength":1}]})";
    Built b = attach(json.str());
    double xEnd = 0.5 + std::sqrt(wyvillLevel(threshold));
    double yNeck = std::sqrt(wyvillLevel(threshold / 2) - 0.25);
    INFO("threshold " << threshold << ": end " << xEnd << ", neck " << yNeck);
    std::vector<Crossing> c = crossingsOf(b, {3, 0, 0}, {-1, 0, 0});
    REQUIRE(c.size() == 2);
    REQUIRE(std::abs(c[0].t - (3 - xEnd)) <= tol / 2);
    REQUIRE(std::abs(c[1].t - (3 + xEnd)) <= tol / 2);
    REQUIRE(angleBetween(c[0].normal, {1, 0, 0}) < 1e-9);  // the analytic gradient on the axis
    for (Vec3d d : {Vec3d(0, -1, 0), Vec3d(0, 0, 1)}) {
      std::vector<Crossing> n = crossingsOf(b, -d * 3.0, d);
      REQUIRE(n.size() == 2);
      REQUIRE(std::abs(n[0].t - (3 - yNeck)) <= tol / 2);
      REQUIRE(std::abs(n[1].t - (3 + yNeck)) <= tol / 2);
    }
    // Mirror pairs of random rays (x -> -x) meet the surface at the same distances.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> uni(-1, 1);
    for (int i = 0; i < 300; ++i) {
      Vec3d o{uni(rng) * 3, uni(rng) * 3, 2.5}, d = normalize(Vec3d{uni(rng) * 0.5, uni(rng) * 0.5, 0} - o);
      Vec3d mo(-o.x, o.y, o.z), md(-d.x, d.y, d.z);
      std::vector<Crossing> a = crossingsOf(b, o, d), m = crossingsOf(b, mo, md);
      REQUIRE(a.size() == m.size());
      for (size_t k = 0; k < a.size(); ++k) REQUIRE(std::abs(a[k].t - m[k].t) <= tol);
    }
  }
}

TEST_CASE("Implicit.ParseErrorsNameTheColumn", "[implicit]") {
  auto err = [](const std::string& e) {
    try {
      attach(expression(e, 1));
    } catch (const std::exception& x) {
      return std::string(x.what());
    }
    return std::string("(no error)");
  };
  const std::string p = "test: x.expression: ";
  CHECK(err("x*x + $") == p + "column 7: unexpected character '$'");
  CHECK(err("x*x +") ==
        p + "column 6: expected a number, x, y, z, a function or '(', found the end of the expression");
  CHECK(err("x + )") == p + "column 5: expected a number, x, y, z, a function or '(', found ')'");
  CHECK(err("") ==
        p + "column 1: expected a number, x, y, z, a function or '(', found the end of the expression");
  CHECK(err("(x + y") ==
        p + "column 7: expected ')' to close the '(' at column 1, found the end of the expression");
  CHECK(err("foo(x) - 1") ==
        p + "column 1: unknown name 'foo' (known: x, y, z, sqrt, abs, sin, cos, exp, min, max)");
  CHECK(err("2 * min(x) - 1") == p + "column 5: 'min' takes 2 arguments, got 1");
  CHECK(err("sqrt(x, y)") == p + "column 1: 'sqrt' takes 1 argument, got 2");
  CHECK(err("sqrt x") == p + "column 6: expected '(' after 'sqrt', found 'x'");
  CHECK(err("max(x, y") ==
        p + "column 9: expected ',' or ')' in the arguments of 'max', found the end of the expression");
  CHECK(err("x y") == p + "column 3: expected an operator, found 'y'");
  CHECK(err("1e+ * x") == p + "column 4: expected the digits of an exponent");
  CHECK(err("1.2.3") == p + "column 4: expected an operator, found '.3'");
  CHECK(err(std::string(120, '(') + "x" + std::string(120, ')')) ==
        p + "column 101: the expression is nested too deeply (more than 100 levels)");
  auto build = [](const std::string& s) { return attach(s); };
  REQUIRE_THROWS_WITH(build(R"({"type":"implicit","expression":"x"})"),
                      "test: x.bounds: missing required key (an expression needs its object-space box)");
  REQUIRE_THROWS_WITH(build(R"({"type":"implicit","expression":"x","blobs":[]})"),
                      "test: x: give exactly one of 'expression' and 'blobs'");
  REQUIRE_THROWS_WITH(build(R"({"type":"implicit","blobs":[]})"),
                      "test: x.blobs: expected at least one blob");
  REQUIRE_THROWS_WITH(build(R"({"type":"implicit","blobs":[{"center":[0,0,0],"radius":-1}]})"),
                      "test: x.blobs[0].radius: expected a positive number, got -1");
  REQUIRE_THROWS_WITH(build(expression("x", 1, ",\"threshold\":1")),
                      "test: x.threshold: only blobs take a threshold (write it into the expression)");
  REQUIRE_THROWS_WITH(build(expression("x", 1, ",\"tolerance\":0")),
                      "test: x.tolerance: expected a positive number, got 0");
}

TEST_CASE("Implicit.PrecedenceAndFunctionsSeenThroughGeometry", "[implicit]") {
  // Each F is a plane x = x0 (or has its first zero there) on the ray along +x from x = -2;
  // a wrong precedence or associativity would move or remove the plane (noted at each).
  struct Case {
    const char* e;
    double x0;
  };
  const Case cases[] = {
      {"2^3^2 - 512 + x", 0},    // right-associative: 2^9 (left: 64, plane at 448: a miss)
      {"-x^2 + 0.25", -0.5},     // -(x^2) (with (-x)^2 F > 0 everywhere: a miss)
      {"8/2/2 - 2 + x", 0},      // left-associative (right: 8/(2/2) = 8)
      {"1 - 2 - 3 + 4 + x", 0},  // left-associative
      {"2 + 3 * x", -2.0 / 3},   // * before +
      {"(x + 1) * 2 - 2.5", 0.25},
      {"-(-x) - 0.2", 0.2},
      {".5e1 * x - 1", 0.2},
      {"sqrt(4) - 2 + x", 0},
      {"abs(x) - 0.5", -0.5},
      {"exp(0) - 1 + x", 0},
      {"cos(0) - 1 + sin(0) + x - 0.3", 0.3},
      {"max(x, -1) - 0.25", 0.25},
      {"min(x, 1) + 0.25", -0.25},
      {"x^-1 + 2", -0.5},   // integer powers: 1 / x, with -(0.5)^-1 = -2
      {"-2^2 + 4 + x", 0},  // -(2^2)
  };
  for (const Case& c : cases) {
    INFO(c.e);
    Built b = attach(expression(c.e, 1, ",\"lipschitz\":100,\"tolerance\":1e-7"));
    std::vector<Crossing> x = crossingsOf(b, {-2, 0, 0}, {1, 0, 0});
    REQUIRE_FALSE(x.empty());
    REQUIRE(std::abs(x[0].t - (2 + c.x0)) < 1e-7);
  }
  // Normals by automatic differentiation: the ellipsoid x^2 + 2 y^2 + 3 z^2 = 1 has
  // grad F = (2x, 4y, 6z); the hit's normal matches it at the hit point to 1e-12.
  Built e = attach(expression("x*x + 2*y*y + 3*z*z - 1", 1.1, ",\"lipschitz\":7,\"tolerance\":1e-6"));
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> uni(-1, 1);
  for (int i = 0; i < 200; ++i) {
    Vec3d o = normalize(Vec3d{uni(rng), uni(rng), uni(rng)}) * 3.0;
    Vec3d d = normalize(-o + Vec3d(uni(rng), 0, 0) * 0.3);
    for (const Crossing& c : crossingsOf(e, o, d)) {
      Vec3d p = o + d * c.t;
      REQUIRE(angleBetween(c.normal, Vec3d(2 * p.x, 4 * p.y, 6 * p.z)) < 1e-12);
      REQUIRE(std::abs(p.x * p.x + 2 * p.y * p.y + 3 * p.z * p.z - 1) < 1e-5);
    }
  }
}

TEST_CASE("Implicit.TangentSpawnedAndFarRays", "[implicit]") {
  Built b = attach(expression("sqrt(x*x + y*y + z*z) - 1", 1.2, ",\"lipschitz\":1,\"tolerance\":1e-5"));
  // Tangent to the unit sphere (x = 1): no crossing, no NaN; 1e-6 inside the chord is
  // 2 sqrt(2e-6) = 2.8e-3 long (> tolerance): found; 1e-6 outside: nothing.
  REQUIRE(crossingsOf(b, {1, 0, -3}, {0, 0, 1}).empty());
  std::vector<Crossing> in = crossingsOf(b, {1 - 1e-6, 0, -3}, {0, 0, 1});
  REQUIRE(in.size() == 2);
  double z = std::sqrt(1 - (1 - 1e-6) * (1 - 1e-6));
  REQUIRE(std::abs(in[0].t - (3 - z)) <= 5e-6);
  REQUIRE(crossingsOf(b, {1 + 1e-6, 0, -3}, {0, 0, 1}).empty());
  Hit tangent = trace(b, {1, 0, -3}, {0, 0, 1});
  if (tangent.hit) REQUIRE(isFinite(tangent.s.p));
  // Reflected and refracted rays from hits, offset by pError (which includes the
  // tolerance): the reflected ray leaves the convex sphere (a miss), the refracted one
  // finds the far side at the chord's length, never again at t ~ 0.
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> uni(-1, 1);
  int self = 0, wrong = 0, n = 0;
  for (int i = 0; i < 1000; ++i) {
    Vec3d o = normalize(Vec3d{uni(rng), uni(rng), uni(rng)}) * 3.0;
    Vec3f d(normalize(Vec3d{uni(rng), uni(rng), uni(rng)} * 0.9 - o));
    Hit h = trace(b, Vec3f(o), d);
    if (!h.hit) continue;
    ++n;
    Vec3f wr = reflectDirection(-d, h.s.ng), wt;
    REQUIRE(refractDirection(-d, h.s.ng, 1 / 1.5f, wt));
    self += trace(b, offsetRayOrigin(h.s.p, h.s.pError, h.s.ng, wr), wr).hit;
    Hit far = trace(b, offsetRayOrigin(h.s.p, h.s.pError, h.s.ng, wt), wt);
    double chord = -2 * dot(Vec3d(wt), Vec3d(h.s.ng));
    if (!far.hit || far.t < 1e-3)
      ++self;
    else if (std::abs(far.t - chord) > 1e-4)
      ++wrong;
  }
  REQUIRE(n > 300);
  REQUIRE(self == 0);
  REQUIRE(wrong == 0);
  // 1e5 from the origin: solved in object space (double), hits within tolerance of the
  // sphere along the exact float ray, pError covering the float rounding there.
  Built f = attach(
      expression("sqrt(x*x + y*y + z*z) - 1", 1.2,
                 ",\"lipschitz\":1,\"tolerance\":1e-5,\"transform\":[{\"translate\":[1e5,-3e4,2e4]}]"));
  const Vec3d C(1e5, -3e4, 2e4);
  Hit axis = trace(f, Vec3f(C + Vec3d(-5, 0, 0)), {1, 0, 0});
  REQUIRE(axis.hit);
  REQUIRE(std::abs(axis.t - 4) <= 5e-6);
  REQUIRE(angleBetween(Vec3d(axis.s.ng), {-1, 0, 0}) < 1e-5);
  REQUIRE(std::abs(length(Vec3d(axis.s.p) - C) - 1) <= length(Vec3d(axis.s.pError)));
}
