// The polygon shape (plugin quadrics): ray-plane then inclusion (seed 3.4.2.4), with the
// crossing-number and angle-sum tests agreeing, concave shapes, rays through vertices and
// edges, spawned rays, and the refusal of non-planar or non-simple input.
#include <catch2/catch.hpp>
#include <random>

#include "core/math/float_error.h"
#include "plugins/quadrics/polygon_inclusion.h"
#include "test_helpers.h"

using namespace lancer;
using polygon::Point2;

namespace {

struct Poly {
  std::unique_ptr<Shape> shape;
  std::unique_ptr<EmbreeScene> scene;
};

Poly makePoly(const Json& j) {
  Poly p;
  p.shape = test::build<Shape>(TypeCategory::Shape, j);
  p.scene = std::make_unique<EmbreeScene>();
  p.shape->attach(*p.scene, ~0u);
  p.scene->commit();
  return p;
}

Json polyJson(const std::vector<Point2>& v, const char* inclusion, const Json& transform = Json::array()) {
  Json verts = Json::array();
  for (const Point2& p : v) verts.push_back({p.x, p.y, 0.0});
  return {{"type", "polygon"}, {"vertices", verts}, {"inclusion", inclusion}, {"transform", transform}};
}

bool hits(const Poly& p, Vec3f o, Vec3f d, RayHit* out = nullptr) {
  Ray r;
  r.origin = o;
  r.direction = d;
  RayHit rh;
  bool h = p.scene->intersect(r, rh);
  if (out) *out = rh;
  return h;
}

// A random simple polygon: star-shaped about the origin (sorted angles, random radii) is
// non-convex in general; with equal radii it is convex.
std::vector<Point2> randomPolygon(std::mt19937& rng, int n, bool convex) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> angles;
  for (int i = 0; i < n; ++i) angles.push_back(2 * M_PI * (i + 0.8 * u(rng)) / n);
  std::vector<Point2> v;
  double rx = 0.5 + u(rng), ry = 0.5 + u(rng);
  for (double a : angles) {
    double r = convex ? 1.0 : 0.25 + 0.75 * u(rng);
    v.push_back({rx * r * std::cos(a), ry * r * std::sin(a)});
  }
  return v;
}

std::vector<Point2> star(int points, double outer, double inner) {
  std::vector<Point2> v;
  for (int i = 0; i < 2 * points; ++i) {
    double a = M_PI * i / points + M_PI / 2, r = i % 2 ? inner : outer;
    v.push_back({r * std::cos(a), r * std::sin(a)});
  }
  return v;
}

const std::vector<Point2> kL = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};

}  // namespace

TEST_CASE("Polygon.InclusionTestsAgree", "[polygon]") {
  // Thousands of random points on random convex and non-convex polygons (n = 3..40): the
  // two tests agree on every point farther than 1e-9 from the boundary (both are exact up
  // to a few ulps there; within it they may decide differently, by design).
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.6, 1.6);
  int compared = 0, inside = 0;
  for (int poly = 0; poly < 200; ++poly) {
    bool convex = poly % 2 == 0;
    auto v = randomPolygon(rng, 3 + poly % 38, convex);
    for (int i = 0; i < 200; ++i) {
      Point2 p{u(rng), u(rng)};
      if (polygon::boundaryDistance(v.data(), v.size(), p) < 1e-9) continue;
      bool a = polygon::insideCrossing(v.data(), v.size(), p),
           b = polygon::insideAngleSum(v.data(), v.size(), p);
      INFO("polygon " << poly << " point " << p.x << "," << p.y);
      REQUIRE(a == b);
      ++compared, inside += a;
    }
  }
  REQUIRE(compared > 39000);
  REQUIRE(inside > 5000);
  // and through the shape: the same random rays at the two "inclusion" settings of random
  // polygons, placed by a rotation and translation, hit and miss alike
  Json transform = Json::parse(R"([{"rotate":[1,0.4,0.2,50]},{"translate":[0.5,-2,3]}])");
  Transform toWorld = readTransform(Params(Json{{"transform", transform}}, "t", "x"), "transform");
  int rays = 0, hitCount = 0;
  for (int poly = 0; poly < 40; ++poly) {
    auto v = randomPolygon(rng, 3 + poly, poly % 2 == 0);
    Poly crossing = makePoly(polyJson(v, "crossing", transform)),
         angle = makePoly(polyJson(v, "angle_sum", transform));
    for (int i = 0; i < 250; ++i) {
      Point2 q{u(rng), u(rng)};
      if (polygon::boundaryDistance(v.data(), v.size(), q) < 1e-5) continue;  // float rays: 1e-5 margin
      Vec3d target = toWorld.point(Vec3d(q.x, q.y, 0)), from = target + Vec3d{u(rng), u(rng), 4};
      Vec3f o = Vec3f(from), d = Vec3f(normalize(target - from));
      RayHit a, b;
      bool ha = hits(crossing, o, d, &a), hb = hits(angle, o, d, &b);
      REQUIRE(ha == hb);
      bool in = polygon::insideCrossing(v.data(), v.size(), q);
      REQUIRE(ha == in);
      if (ha) REQUIRE(a.t == b.t);
      ++rays, hitCount += ha;
    }
  }
  REQUIRE(rays > 9000);
  REQUIRE(hitCount > 1500);
}

TEST_CASE("Polygon.ConcaveShapesAndAnalyticHits", "[polygon]") {
  // The L (the unit square at (1,1) cut out of a 2x2 square) and a five-pointed star, seen
  // straight down from z = 3: known points inside and outside (the notches), t = 3, the
  // normal +z by the right-hand rule, uv the plane coordinates over the bounding rectangle.
  for (const char* inclusion : {"crossing", "angle_sum"}) {
    Poly l = makePoly(polyJson(kL, inclusion));
    Vec3f down(0, 0, -1);
    for (auto [x, y, in] : std::vector<std::tuple<float, float, bool>>{{0.5f, 0.5f, true},
                                                                       {1.5f, 0.5f, true},
                                                                       {0.5f, 1.5f, true},
                                                                       {1.5f, 1.5f, false},
                                                                       {1.01f, 1.01f, false},
                                                                       {0.99f, 1.99f, true},
                                                                       {2.5f, 0.5f, false},
                                                                       {-0.1f, 1, false}}) {
      RayHit rh;
      INFO(inclusion << " L at " << x << "," << y);
      REQUIRE(hits(l, {x, y, 3}, down, &rh) == in);
      if (!in) continue;
      REQUIRE(rh.t == 3.0f);
      Ray r;
      r.origin = {x, y, 3};
      r.direction = down;
      SurfaceHit h = l.shape->surfaceHit(r, rh);
      REQUIRE(h.ng == Vec3f(0, 0, 1));
      REQUIRE(std::abs(h.uv.x - x / 2) < 1e-6f);
      REQUIRE(std::abs(h.uv.y - y / 2) < 1e-6f);
      REQUIRE(h.p == Vec3f(x, y, 0));
    }
    Poly s = makePoly(polyJson(star(5, 1.0, 0.4), inclusion));
    REQUIRE(hits(s, {0, 0, 3}, down));              // the centre
    REQUIRE(hits(s, {0, 0.9f, 3}, down));           // inside the top point
    REQUIRE_FALSE(hits(s, {0.3f, 0.6f, 3}, down));  // in the notch between two points
    REQUIRE_FALSE(hits(s, {0, -0.6f, 3}, down));    // the notch below the centre
    REQUIRE(hits(s, {0, -0.35f, 3}, down));         // just inside that notch's vertex
  }
  // the clockwise L faces -z; a mirroring transform keeps the right-hand-rule side
  std::vector<Point2> cw(kL.rbegin(), kL.rend());
  Poly back = makePoly(polyJson(cw, "crossing"));
  RayHit rh;
  Ray r;
  r.origin = {0.5f, 0.5f, 3};
  r.direction = {0, 0, -1};
  REQUIRE(hits(back, r.origin, r.direction, &rh));
  REQUIRE(back.shape->surfaceHit(r, rh).ng == Vec3f(0, 0, -1));
  Poly mirrored = makePoly(polyJson(kL, "crossing", Json::parse(R"([{"scale":[1,1,-1]}])")));
  REQUIRE(hits(mirrored, r.origin, r.direction, &rh));
  REQUIRE(mirrored.shape->surfaceHit(r, rh).ng == Vec3f(0, 0, -1));
  REQUIRE(std::abs(makePoly(polyJson(kL, "crossing")).shape->area() - 3) < 1e-6f);
}

TEST_CASE("Polygon.VerticesAndEdgesAreDeterministic", "[polygon]") {
  // Rays exactly through a vertex or an edge get the same answer every time, and two
  // coplanar polygons sharing a slanted edge are watertight under the crossing test: rays
  // at (or within float rounding of) the shared edge, inside the union, hit exactly one.
  std::vector<Point2> left = {{0, 0}, {1, 0}, {1.3, 1}, {0, 1}}, right = {{1, 0}, {2, 0}, {2, 1}, {1.3, 1}};
  Poly a = makePoly(polyJson(left, "crossing")), b = makePoly(polyJson(right, "crossing"));
  Poly whole = makePoly(polyJson(kL, "crossing")), wholeAngle = makePoly(polyJson(kL, "angle_sum"));
  Vec3f down(0, 0, -1);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(1e-6f, 1 - 1e-6f);
  for (int i = 0; i < 5000; ++i) {
    float y = i < 3 ? 0.25f * float(i + 1) : u(rng);
    Vec3f o(1 + 0.3f * y, y, 2);
    if (i % 3 == 1) o.x = nextFloatUp(o.x);
    if (i % 3 == 2) o.x = nextFloatDown(o.x);
    int count = hits(a, o, down) + hits(b, o, down);
    INFO("shared edge at y = " << y << " x = " << o.x);
    REQUIRE(count == 1);
  }
  for (float y : {0.0f, 0.5f, 1.0f, 2.0f}) {  // along the L's edge x = 1 and its vertices
    Vec3f o(1, y, 2);
    bool c0 = hits(whole, o, down), a0 = hits(wholeAngle, o, down);
    for (int rep = 0; rep < 3; ++rep) {
      REQUIRE(hits(whole, o, down) == c0);
      REQUIRE(hits(wholeAngle, o, down) == a0);
    }
  }
  // oblique rays through every vertex of the L: deterministic and finite
  for (const Point2& v : kL) {
    Vec3f target(float(v.x), float(v.y), 0), o = target + Vec3f(0.3f, -0.2f, 2);
    RayHit rh;
    bool h1 = hits(whole, o, normalize(target - o), &rh), h2 = hits(whole, o, normalize(target - o));
    REQUIRE(h1 == h2);
    if (h1) REQUIRE(std::isfinite(rh.t));
  }
  // a ray within the plane sees the polygon edge-on: a miss, not a NaN
  REQUIRE_FALSE(hits(whole, {-1, 0.5f, 0}, {1, 0, 0}));
}

TEST_CASE("Polygon.SpawnedRaysAndFarFromOrigin", "[polygon]") {
  // A tilted concave polygon near the origin and 1e5 away: from each hit, the reflected and
  // transmitted (straight through) rays offset by pError never re-hit the polygon; the hit
  // distance is within 2 float ulps of the exact ray-plane distance.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const char* place :
       {R"([{"rotate":[1,1,0,35]}])", R"([{"rotate":[1,1,0,35]},{"translate":[1e5,-4e4,2e4]}])"}) {
    Json transform = Json::parse(place);
    Transform toWorld = readTransform(Params(Json{{"transform", transform}}, "t", "x"), "transform");
    Poly p = makePoly(polyJson(star(6, 2, 0.8), "crossing", transform));
    Vec3d n = normalize(toWorld.normal(Vec3d(0, 0, 1))), c = toWorld.point(Vec3d(0.0));
    int hitsSeen = 0, selfHits = 0;
    for (int i = 0; i < 2000; ++i) {
      Vec3d target = toWorld.point(Vec3d{u(rng), u(rng), 0}),
            from = target + normalize(Vec3d{u(rng), u(rng), u(rng)}) * 5.0;
      Ray r;
      r.origin = Vec3f(from);
      r.direction = Vec3f(normalize(target - from));
      RayHit rh;
      if (!p.scene->intersect(r, rh)) continue;
      ++hitsSeen;
      double tExact = -dot(n, Vec3d(r.origin) - c) / dot(n, Vec3d(r.direction));
      REQUIRE(std::abs(rh.t - tExact) <=
              2 * std::abs(nextFloatUp(float(tExact)) - float(tExact)) + 1e-9 * length(c));
      SurfaceHit h = p.shape->surfaceHit(r, rh);
      Vec3f wo = -r.direction, nf = faceForward(h.ng, wo);
      for (Vec3f w : {nf * (2 * dot(nf, wo)) - wo, r.direction}) {
        Ray s;
        s.origin = offsetRayOrigin(h.p, h.pError, h.ng, w);
        s.direction = w;
        RayHit again;
        selfHits += p.scene->intersect(s, again);
      }
    }
    REQUIRE(hitsSeen > 300);
    REQUIRE(selfHits == 0);
  }
}

TEST_CASE("Polygon.BadInput", "[polygon]") {
  auto fails = [](const char* text, const char* fragment) {
    REQUIRE_THROWS_WITH(test::build<Shape>(TypeCategory::Shape, test::json(text)), Catch::Contains(fragment));
  };
  fails(R"({"type":"polygon","vertices":[[0,0,0],[1,0,0],[1,1,0.2],[0,1,0]]})", "not planar: vertex");
  fails(R"({"type":"polygon","vertices":[0,0,0, 1,0,0]})", "at least 3");
  fails(R"({"type":"polygon","vertices":[0,0,0, 1,0,0, 2,0,0]})", "zero area");
  fails(R"({"type":"polygon","vertices":[[0,0,0],[1,0,0],[1,1,0],[0,0,0]]})", "do not repeat the first");
  fails(R"({"type":"polygon","vertices":[[0,0,0],[2,2,0],[2,0,0],[0,1,0]]})", "must be simple");
  fails(R"({"type":"polygon","vertices":[[0,0,0],[1,0,0],[0,1,0]],"inclusion":"winding"})", "inclusion");
  fails(R"({"type":"polygon","vertices":[0,0,0, 1,0,0, 0,1]})", "triples");
  // within the tolerance is accepted; a looser tolerance accepts the non-planar one
  REQUIRE(test::build<Shape>(TypeCategory::Shape, test::json(R"({"type":"polygon",
      "vertices":[[0,0,0],[1,0,0],[1,1,1e-7],[0,1,0]]})")));
  REQUIRE(test::build<Shape>(TypeCategory::Shape, test::json(R"({"type":"polygon","planarity_tolerance":0.2,
      "vertices":[[0,0,0],[1,0,0],[1,1,0.2],[0,1,0]]})")));
}
