// Embree's native curves through EmbreeScene::addCurves and core/geometry/curves.h, built
// by the test-only shape plugin "test_curves" (tests/plugin/test_curves.cpp). Every check
// comes with a control that must fail it: a wrong radius, the opposite offset, a wrong
// basis, a point off the curve.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "core/geometry/curves.h"
#include "core/render/renderer.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

const bool kTestPluginPath = test::putTestPluginsFirst();

struct CurveHit {
  bool hit = false;
  RayHit rh;
  SurfaceHit s;
};

CurveHit shoot(const test::AttachedShape& c, Vec3f o, Vec3f d) {
  Ray r;
  r.origin = o;
  r.direction = d;
  CurveHit h;
  if (!c.embree->intersect(r, h.rh)) return h;
  h.hit = true;
  h.s = c.shape->surfaceHit(r, h.rh);
  return h;
}

// The nearest t > 0 where o + t d meets the infinite cylinder y^2 + z^2 = r^2 (axis x).
bool cylinderT(Vec3d o, Vec3d d, double r, double& t) {
  double a = d.y * d.y + d.z * d.z, b = 2 * (o.y * d.y + o.z * d.z), c = o.y * o.y + o.z * o.z - r * r;
  double disc = b * b - 4 * a * c;
  if (a == 0 || disc < 0) return false;
  double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  double t0 = q / a, t1 = c / q;
  if (t0 > t1) std::swap(t0, t1);
  t = t0 > 0 ? t0 : t1;
  return t > 0;
}

std::string straightCurve(const char* basis, const char* curve, double radius) {
  return std::string(R"({"type": "test_curves", "basis": ")") + basis + R"(", "curve": ")" + curve +
         R"(", "points": [-1, 0, 0, -0.3333333, 0, 0, 0.3333333, 0, 0, 1, 0, 0], "radius": )" +
         std::to_string(radius) + "}";
}

}  // namespace

// A straight round curve of radius r along x is the cylinder y^2 + z^2 = r^2 between its
// ends, for the linear basis and for straight (collinear, evenly spaced) bezier, bspline and
// catmull_rom curves alike: over 21 x 21 rays (offsets across it, directions tilted by up to
// 45 degrees along and across it) t agrees with the analytic root to 2e-6 relative, the unit
// normal with (0, y, z) / r to 1e-4 and the hit point with the exact one to kCurveHitError r,
// each point within its pError (Embree's float solvers; the worst errors are printed:
// measured 8e-7, 2.5e-5 and 2.5e-5 r for linear). Control: the same hits against a cylinder
// of radius 1.001 r miss the tolerance on t.
TEST_CASE("Curves.StraightRoundCurvesAreCylinders") {
  const double r = 0.1;
  for (const char* basis : {"linear", "bezier", "bspline", "catmull_rom"}) {
    std::string spec =
        std::string(basis) == "linear"
            ? R"({"type": "test_curves", "basis": "linear", "points": [-1, 0, 0, 1, 0, 0], "radius": 0.1})"
        : std::string(basis) == "bspline"
            ? R"({"type": "test_curves", "basis": "bspline", "points": [-3, 0, 0, -1, 0, 0, 1, 0, 0, 3, 0, 0], "radius": 0.1})"
            : straightCurve(basis, "round", r);
    auto c = test::attach(spec);
    double worstT = 0, worstN = 0, worstP = 0, controlBest = 1e30;
    int hits = 0;
    for (int i = 0; i <= 20; ++i)
      for (int j = 0; j <= 20; ++j) {
        double s = r * (-0.995 + 1.99 * i / 20.0);  // where the ray crosses z = 0, across the curve
        double tilt = -1 + 2.0 * j / 20.0;          // direction: along x, and across in y
        Vec3d d = normalize(Vec3d(tilt, 0.3 * tilt, -1));
        Vec3d o = Vec3d(0.3, s, 0) - d * 3.0;
        CurveHit h = shoot(c, Vec3f(o), Vec3f(d));
        double t;
        bool analytic = cylinderT(Vec3d(Vec3f(o)), Vec3d(Vec3f(d)), r, t);
        INFO(basis << ": s " << s << " tilt " << tilt);
        REQUIRE(analytic);
        REQUIRE(h.hit);
        ++hits;
        Vec3d exact = Vec3d(Vec3f(o)) + Vec3d(Vec3f(d)) * t;
        Vec3d n = normalize(Vec3d(0, exact.y, exact.z));
        worstT = std::max(worstT, std::abs(double(h.rh.t) - t) / t);
        worstN = std::max(worstN, length(Vec3d(h.s.ng) - n));
        for (int k = 0; k < 3; ++k) {
          double err = std::abs(double(h.s.p[k]) - exact[k]);
          worstP = std::max(worstP, err / r);
          CHECK(err <= double(h.s.pError[k]));
        }
        double wide;
        REQUIRE(cylinderT(Vec3d(Vec3f(o)), Vec3d(Vec3f(d)), 1.001 * r, wide));
        controlBest = std::min(controlBest, std::abs(double(h.rh.t) - wide) / wide);
      }
    std::printf("round %s curve as a cylinder: %d hits, worst |dt|/t %.3g, |dn| %.3g, |dp|/r %.3g\n", basis,
                hits, worstT, worstN, worstP);
    INFO(basis);
    CHECK(worstT <= 2e-6);
    CHECK(worstN <= 1e-4);
    CHECK(worstP <= double(kCurveHitError));
    CHECK(controlBest > 2e-6);  // a radius 0.1% off is seen
  }
}

// h, the across-curve offset: for a ray passing at signed distance s from the centre line
// (along b = d x tangent), h = s / r, for round curves (computed from the hit point) and
// flat ones (Embree's v for cubics, the hit point for linear), to 1e-4; and 2v - 1 for
// normal-oriented ribbons facing the ray, along n x tangent. Control: the mirrored offset
// -s / r is off by far more.
TEST_CASE("Curves.AcrossOffsetMatchesGeometry") {
  struct Case {
    const char* basis;
    const char* curve;
  } cases[] = {{"linear", "round"}, {"bezier", "round"}, {"bspline", "round"}, {"catmull_rom", "round"},
               {"linear", "flat"},  {"bezier", "flat"},  {"bspline", "flat"},  {"catmull_rom", "flat"}};
  const double r = 0.05;
  for (const Case& k : cases) {
    // B-spline: points -3..3 make the segment from -1 to 1 (the other segments beyond).
    std::string spec = std::string(k.basis) == "bspline"
                           ? std::string(R"({"type": "test_curves", "basis": "bspline", "curve": ")") +
                                 k.curve +
                                 R"(", "points": [-3, 0, 0, -1, 0, 0, 1, 0, 0, 3, 0, 0], "radius": 0.05})"
                           : straightCurve(k.basis, k.curve, r);
    auto c = test::attach(spec);
    for (double d0 : {-1.0, 1.0})  // the ray from +z or from -z: b flips with d
      for (double f : {-0.9, -0.5, -0.1, 0.0, 0.3, 0.7, 0.95}) {
        Vec3f d(0.2f, 0, float(-d0));
        d = normalize(d);
        // b = d x (1, 0, 0) = (0, d.z, -d.y): a ray offset by s along b.
        Vec3f b = normalize(cross(d, Vec3f(1, 0, 0)));
        Vec3f target = Vec3f(0.25f, 0, 0) + b * float(f * r);
        Vec3f o = target - d * 3.0f;
        CurveHit h = shoot(c, o, d);
        INFO(k.basis << " " << k.curve << " from z " << d0 << " offset " << f);
        REQUIRE(h.hit);
        CHECK(std::abs(h.s.uv.y - f) <= 1e-4);
        if (f != 0) CHECK(std::abs(h.s.uv.y + f) > 0.19);  // control: the mirrored offset
        CHECK(std::abs(dot(normalize(h.s.dpdu), Vec3f(1, 0, 0))) > 0.9999f);
        if (std::string(k.curve) == "flat" && std::string(k.basis) != "linear")
          CHECK(std::abs(h.rh.v - f) <= 1e-4);  // the same quantity as Embree's own v
      }
  }
  // Normal-oriented: a ribbon facing +z; h along n x tangent = +y.
  for (const char* basis : {"bezier", "bspline", "catmull_rom"}) {
    std::string points = std::string(basis) == "bspline"
                             ? "[-3, 0, 0, -1, 0, 0, 1, 0, 0, 3, 0, 0]"
                             : "[-1, 0, 0, -0.3333333, 0, 0, 0.3333333, 0, 0, 1, 0, 0]";
    auto c = test::attach(std::string(R"({"type": "test_curves", "curve": "normal_oriented", "basis": ")") +
                          basis + R"(", "points": )" + points +
                          R"(, "normals": [0,0,1, 0,0,1, 0,0,1, 0,0,1], "radius": 0.05})");
    for (double f : {-0.8, -0.2, 0.0, 0.6}) {
      CurveHit h = shoot(c, Vec3f(0.25f, float(f * r), 2), Vec3f(0, 0, -1));
      INFO(basis << " normal_oriented offset " << f);
      REQUIRE(h.hit);
      CHECK(std::abs(h.s.uv.y - f) <= 1e-4);
      if (f != 0) CHECK(std::abs(h.s.uv.y + f) > 0.39);
      CHECK(h.s.ng.z > 0.9999f);
      CHECK(std::abs(h.rh.t - 2) <= 1e-5);
    }
  }
}

namespace {

// The zig-zag of four control points in the plane z = 0 used for every basis.
const Vec3d kZig[4] = {{-1, 0, 0}, {-0.3, 0.6, 0}, {0.3, -0.6, 0}, {1, 0, 0}};

std::string zigzag(const char* basis, const char* curve) {
  std::string s = std::string(R"({"type": "test_curves", "basis": ")") + basis + R"(", "curve": ")" + curve +
                  R"(", "radius": 0.04, "points": [-1, 0, 0, -0.3, 0.6, 0, 0.3, -0.6, 0, 1, 0, 0])";
  if (std::string(curve) == "normal_oriented") s += R"(, "normals": [0,0,1, 0,0,1, 0,0,1, 0,0,1])";
  return s + "}";
}

// Points the curve of `basis` must pass through, from the basis' own definition (not from
// curves.cpp): the middles of its segments, its joints, and its two ends moved inwards by
// r / 2 along the end tangent (an end itself is the ribbons' edge, where a ray may pass).
std::vector<Vec3d> expectedPoints(const std::string& basis, double r) {
  const Vec3d* P = kZig;
  auto inwards = [&](const Vec3d& end, const Vec3d& towards) { return end + normalize(towards) * (0.5 * r); };
  if (basis == "linear")
    return {inwards(P[0], P[1] - P[0]), P[1], P[2], inwards(P[3], P[2] - P[3]), (P[0] + P[1]) * 0.5,
            (P[2] + P[3]) * 0.5};
  if (basis == "bezier")
    return {inwards(P[0], P[1] - P[0]), inwards(P[3], P[2] - P[3]),
            (P[0] + P[1] * 3.0 + P[2] * 3.0 + P[3]) / 8.0};
  if (basis == "bspline")
    return {inwards((P[0] + P[1] * 4.0 + P[2]) / 6.0, P[2] - P[0]),
            inwards((P[1] + P[2] * 4.0 + P[3]) / 6.0, P[1] - P[3]),
            (P[0] + P[1] * 23.0 + P[2] * 23.0 + P[3]) / 48.0};
  // catmull_rom with the ends duplicated by the shape: through every point; the middle
  // of the inner segment is (-P0 + 9 P1 + 9 P2 - P3) / 16.
  return {inwards(P[0], P[1] - P[0]), P[1], P[2], inwards(P[3], P[2] - P[3]),
          (P[0] * -1.0 + P[1] * 9.0 + P[2] * 9.0 - P[3]) / 16.0};
}

}  // namespace

// Each basis and type, a zig-zag of 4 points in z = 0: rays straight down onto every point
// the basis must pass through hit the curve (round: at z = r, t = 2 - r; ribbons: at z = 0,
// t = 2), with the hit's centre c(u) within 1% of the point aimed at; and curves.cpp's
// basis agrees with Embree's (rtcInterpolate1) at every hit to 1e-5. Controls: a ray
// 3 r beside the point (across the curve in the plane) misses it, and rays at the points
// a basis does not pass through (bezier's and bspline's inner control points, bspline's
// ends) miss.
TEST_CASE("Curves.EveryBasisAndTypeHitsWhereExpected") {
  const double r = 0.04;
  for (const char* basis : {"linear", "bezier", "bspline", "catmull_rom"})
    for (const char* curve : {"round", "flat", "normal_oriented"}) {
      if (std::string(basis) == "linear" && std::string(curve) == "normal_oriented") {
        REQUIRE_THROWS_WITH(
            test::attach(zigzag(basis, curve)),
            "test: x.curve: normal_oriented curves need a cubic basis (bezier, bspline or catmull_rom)");
        continue;
      }
      auto c = test::attach(zigzag(basis, curve));
      CurveBasis b = std::string(basis) == "linear"    ? CurveBasis::Linear
                     : std::string(basis) == "bezier"  ? CurveBasis::Bezier
                     : std::string(basis) == "bspline" ? CurveBasis::BSpline
                                                       : CurveBasis::CatmullRom;
      for (const Vec3d& point : expectedPoints(basis, r)) {
        INFO(basis << " " << curve << " at " << point.x << " " << point.y);
        CurveHit h = shoot(c, Vec3f(Vec3d(point.x, point.y, 2)), Vec3f(0, 0, -1));
        REQUIRE(h.hit);
        double t = std::string(curve) == "round" ? 2 - r : 2;
        CHECK(std::abs(h.rh.t - t) <= 2e-3 * r);
        float value[4], derivative[4];
        c.embree->interpolateCurve(h.rh.geomId, h.rh.primId, h.rh.u, value, derivative);
        // The segment's first control point, as the shape laid them out (catmull_rom has
        // its first point duplicated in front).
        uint32_t start = b == CurveBasis::Bezier ? 3 * h.rh.primId : h.rh.primId;
        std::vector<CurveVertex> layout;
        std::vector<CurveVertex> zig;
        for (const Vec3d& p : kZig) zig.push_back({Vec3f(p), float(r)});
        layout = b == CurveBasis::CatmullRom ? catmullRomWithEnds(zig) : zig;
        CurvePoint mine = evaluateCurve(b, &layout[start], h.rh.u);
        for (int k = 0; k < 3; ++k) {
          CHECK(std::abs(mine.p[k] - value[k]) <= 1e-5);
          CHECK(std::abs(mine.dpdu[k] - derivative[k]) <= 1e-4 * std::max(1.0, length(mine.dpdu)));
        }
        CHECK(std::abs(mine.radius - value[3]) <= 1e-6);
        CHECK(length(Vec3d(mine.p.x, mine.p.y, 0) - point) <= 0.01);
        // Control: 3 r beside the point, across the curve in its plane: no hit there.
        Vec3d across = normalize(cross(Vec3d(0, 0, 1), mine.dpdu)) * (3 * r);
        CurveHit beside = shoot(c, Vec3f(point + across + Vec3d(0, 0, 2)), Vec3f(0, 0, -1));
        CHECK((!beside.hit || std::abs(beside.rh.t - t) > 2e-3 * r ||
               length(Vec3d(beside.s.p) - point) > 2 * r));
      }
    }
  // Control: the bases differ: bezier and bspline do not pass through their inner control
  // points (which linear and catmull_rom do, above), nor bspline through its end points.
  auto down = [](const Vec3d& p) { return Vec3f(p + Vec3d(0.0, 0.0, 2.0)); };
  for (const char* basis : {"bezier", "bspline"}) {
    auto c = test::attach(zigzag(basis, "round"));
    INFO(basis);
    CHECK_FALSE(shoot(c, down(kZig[1]), Vec3f(0, 0, -1)).hit);
    CHECK_FALSE(shoot(c, down(kZig[2]), Vec3f(0, 0, -1)).hit);
  }
  auto bspline = test::attach(zigzag("bspline", "round"));
  CHECK_FALSE(shoot(bspline, down(kZig[0]), Vec3f(0, 0, -1)).hit);
  CHECK_FALSE(shoot(bspline, down(kZig[3]), Vec3f(0, 0, -1)).hit);
}

// Through the whole engine: a scene of one curve of each kind, rendered (8 x 8 pixels,
// orthographic, one sample at pixel centres) has coverage 1 at the pixel over the curve's
// middle and 0 in a corner, for each basis and type. Control: the same scene with the
// curve moved out of view covers nothing.
TEST_CASE("Curves.RenderThroughTheScene") {
  for (const char* basis : {"linear", "bezier", "bspline", "catmull_rom"})
    for (const char* curve : {"round", "flat", "normal_oriented"}) {
      if (std::string(basis) == "linear" && std::string(curve) == "normal_oriented") continue;
      std::string points = std::string(basis) == "bspline"
                               ? "[-3, 0, 0, -1, 0, 0, 1, 0, 0, 3, 0, 0]"
                               : "[-1, 0, 0, -0.3333333, 0, 0, 0.3333333, 0, 0, 1, 0, 0]";
      for (double shift : {0.0, 5.0}) {
        std::string normals =
            std::string(curve) == "normal_oriented" ? R"(, "normals": [0,0,1, 0,0,1, 0,0,1, 0,0,1])" : "";
        std::string text =
            std::string(
                R"({"camera": {"type": "orthographic", "position": [0, 0, 3], "look_at": [0, 0, 0], "height": 2},
          "film": {"width": 8, "height": 8, "spp": 1, "jitter": false},
          "lights": [{"type": "directional", "direction": [0, 0, -1], "intensity": 1}],
          "objects": [{"type": "test_curves", "basis": ")") +
            basis + R"(", "curve": ")" + curve + R"(", "radius": 0.2,
             "points": )" +
            points + normals + R"(, "transform": [{"translate": [0, )" + std::to_string(shift) +
            R"(, 0]}]}]})";
        auto scene = test::scene(text.c_str());
        RenderControl control;
        ImageChannels image = render(*scene, {0, 1}, control).film.resolve(1, scene->film.aovs);
        size_t channels = image.channelNames.size();
        auto alpha = [&](int x, int y) { return image.pixels[(size_t(y) * 8 + size_t(x)) * channels + 3]; };
        INFO(basis << " " << curve << " shifted " << shift);
        if (shift == 0) {
          CHECK(alpha(4, 3) == 1.0f);  // the pixel whose centre is at (0.125, 0.125): on the curve
          CHECK(alpha(0, 0) == 0.0f);
        } else {
          CHECK(alpha(4, 3) == 0.0f);  // control: nothing where the curve was
        }
        REQUIRE(scene->plugins.count("lancer_test_curves") == 1);
      }
    }
}

// test_curves' strands and errors: two catmull_rom strands of 3 and 2 points make 2 + 1
// segments (ends duplicated per strand), and a ray at the second strand's first point hits
// segment 2; a bezier strand of 5 points, normals on a round curve and a non-uniform
// scale are refused. Control: the same ray 0.3 to the side misses.
TEST_CASE("Curves.StrandsAndErrors") {
  auto c = test::attach(R"({"type": "test_curves", "basis": "catmull_rom", "radius": 0.05,
    "points": [-1, 0, 0, 0, 0.2, 0, 1, 0, 0, -1, 1, 0, 1, 1, 0], "strands": [3, 2]})");
  CHECK(c.shape->describe() == "curves: 3 round catmull_rom segments");
  CurveHit h = shoot(c, Vec3f(-0.99f, 1, 2), Vec3f(0, 0, -1));
  REQUIRE(h.hit);
  CHECK(h.rh.primId == 2);
  CHECK_FALSE(shoot(c, Vec3f(-0.99f, 1.3f, 2), Vec3f(0, 0, -1)).hit);
  REQUIRE_THROWS_WITH(
      test::attach(
          R"({"type": "test_curves", "basis": "bezier", "points": [0,0,0, 1,0,0, 2,0,0, 3,0,0, 4,0,0]})"),
      "test: x.points: strand 0 has 5 points; a bezier strand needs 3k + 1 points (k >= 1)");
  REQUIRE_THROWS_WITH(
      test::attach(R"({"type": "test_curves", "points": [0,0,0, 1,0,0], "normals": [0,0,1, 0,0,1]})"),
      "test: x.normals: only normal_oriented curves take normals");
  REQUIRE_THROWS_WITH(
      test::attach(
          R"({"type": "test_curves", "points": [0,0,0, 1,0,0], "transform": [{"scale": [1, 2, 1]}]})"),
      "test: x.transform: curves take only rotations, uniform scales and translations");
}
