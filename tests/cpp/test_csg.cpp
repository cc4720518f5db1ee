// CSG (plugin csg) and the Solid views of box and closed mesh: hit distances and normals
// against analytic values, coincident faces, rays spawned on the surface, far from the
// origin, grazing rays, and bad input. Tolerances are stated at each check: analytic
// distances are computed in double, Embree reports t as a float, so Embree-path checks
// use a few float ulps of t; Solid-path checks (double throughout) use 1e-12.
#include <catch2/catch.hpp>
#include <random>
#include <sstream>

#include "core/error.h"
#include "core/geometry/solid.h"
#include "core/math/float_error.h"
#include "core/render/renderer.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

std::unique_ptr<RenderScene> one(const std::string& object) {
  return test::scene(("{\"objects\":[" + object + "]}").c_str());
}

std::unique_ptr<Shape> shape(const std::string& object) {
  return test::build<Shape>(TypeCategory::Shape, Json::parse(object));
}

std::string csg(const char* op, const std::string& l, const std::string& r, const std::string& extra = "") {
  return std::string("{\"type\":\"csg\",\"op\":\"") + op + "\",\"left\":" + l + ",\"right\":" + r + extra +
         "}";
}

std::string sphere(Vec3d c, double r) {
  std::ostringstream s;
  s.precision(17);
  s << "{\"type\":\"sphere\",\"center\":[" << c.x << "," << c.y << "," << c.z << "],\"radius\":" << r << "}";
  return s.str();
}

std::string box(Vec3d lo, Vec3d hi, const std::string& extra = "") {
  std::ostringstream s;
  s.precision(17);
  s << "{\"type\":\"box\",\"min\":[" << lo.x << "," << lo.y << "," << lo.z << "],\"max\":[" << hi.x << ","
    << hi.y << "," << hi.z << "]" << extra << "}";
  return s.str();
}

// The same box as an inline closed mesh: 8 corners (index x + 2y + 4z), 12 outward triangles.
std::string cubeMesh(Vec3d lo, Vec3d hi, const std::string& extra = "") {
  std::ostringstream s;
  s.precision(17);
  s << "{\"type\":\"mesh\",\"vertices\":[";
  for (int i = 0; i < 8; ++i)
    s << (i ? "," : "") << (i & 1 ? hi.x : lo.x) << "," << (i & 2 ? hi.y : lo.y) << ","
      << (i & 4 ? hi.z : lo.z);
  s << "],\"indices\":[0,4,6,0,6,2,1,3,7,1,7,5,0,1,5,0,5,4,2,6,7,2,7,3,0,2,3,0,3,1,4,5,7,4,7,6]" << extra
    << "}";
  return s.str();
}

using test::Hit;

Hit trace(const Scene& scene, Vec3f o, Vec3f d, float tMin = 0) {
  auto shapeOf = [&](uint32_t id) -> const Shape& { return *scene.objects[id].shape; };
  return test::trace(*scene.embree, shapeOf, o, d, tMin, kSecondaryRayMask);
}

bool finite(const Hit& h) {
  return std::isfinite(h.t) && isFinite(h.s.p) && isFinite(h.s.pError) && isFinite(h.s.ng) &&
         isFinite(h.s.ns) && std::abs(length(h.s.ng) - 1) < 1e-5f;
}

std::vector<Crossing> crossingsOf(const Shape& s, Vec3d o, Vec3d d, double tMin = 0) {
  std::vector<Crossing> out;
  REQUIRE(s.solid());
  s.solid()->crossings(o, d, tMin, std::numeric_limits<double>::infinity(), out);
  return out;
}

// atan2 keeps small angles exact where acos of a rounded dot product would not.
double angleBetween(Vec3d a, Vec3d b) {
  return std::atan2(length(cross(a, b)), dot(a, b));
}

// A float-t check: |t - expected| within 4 float ulps of t.
bool closeT(float t, double expected) {
  return std::abs(double(t) - expected) <= 4 * 6e-8 * std::abs(expected);
}

const std::string kA = sphere({-0.5, 0, 0}, 1), kB = sphere({0.5, 0, 0}, 1);

}  // namespace

TEST_CASE("Csg.TwoSpheresAnalytic", "[csg]") {
  // From (x0, 5, 0) straight down: sphere (cx, 0, 0) r 1 is met at y = sqrt(1 - (x0 - cx)^2).
  auto yOn = [](double x0, double cx) { return std::sqrt(1 - (x0 - cx) * (x0 - cx)); };
  Vec3d down(0, -1, 0);
  SECTION("union: the higher surface, B at x0 = 0.3") {
    auto s = shape(csg("union", kA, kB));
    auto c = crossingsOf(*s, {0.3, 5, 0}, down);
    REQUIRE(c.size() == 2);
    REQUIRE(c[0].entering);
    REQUIRE(c[0].t == Approx(5 - yOn(0.3, 0.5)).epsilon(1e-12));
    REQUIRE(angleBetween(c[0].normal, {-0.2, yOn(0.3, 0.5), 0}) < 1e-12);
    REQUIRE(c[1].t == Approx(5 + yOn(0.3, 0.5)).epsilon(1e-12));
    // along the axis: from x = -1.5 to 1.5
    c = crossingsOf(*s, {-5, 0, 0}, {1, 0, 0});
    REQUIRE(c.size() == 2);
    REQUIRE(c[0].t == Approx(3.5).epsilon(1e-12));
    REQUIRE(c[1].t == Approx(6.5).epsilon(1e-12));
  }
  SECTION("intersection: the lens, A's surface at x0 = 0.3") {
    auto scene = one(csg("intersection", kA, kB));
    Hit h = trace(*scene, {0.3f, 5, 0}, {0, -1, 0});
    REQUIRE(h.hit);
    REQUIRE(finite(h));
    REQUIRE(closeT(h.t, 5 - yOn(0.3, -0.5)));
    REQUIRE(angleBetween(Vec3d(h.s.ng), {0.8, 0.6, 0}) < 1e-6);
    auto c = crossingsOf(*scene->objects[0].shape, {0.3, 5, 0}, down);
    REQUIRE(c.size() == 2);
    REQUIRE(c[1].t == Approx(5 + 0.6).epsilon(1e-12));
    REQUIRE(angleBetween(c[1].normal, {0.8, -0.6, 0}) < 1e-12);
    // From inside, at the lens' centre, upwards: the first crossing leaves; both spheres'
    // surfaces meet there at the same t, one boundary (the left operand's normal).
    c = crossingsOf(*scene->objects[0].shape, {0, 0, 0}, {0, 1, 0});
    REQUIRE(c.size() == 1);
    REQUIRE_FALSE(c[0].entering);
    REQUIRE(c[0].t == Approx(std::sqrt(0.75)).epsilon(1e-12));
    REQUIRE(angleBetween(c[0].normal, {0.5, std::sqrt(0.75), 0}) < 1e-12);
    // outside the lens (|x| > 0.5) nothing
    REQUIRE_FALSE(trace(*scene, {0.6f, 5, 0}, {0, -1, 0}).hit);
  }
  SECTION("difference: A minus B, the bite's face points into the bite") {
    auto scene = one(csg("difference", kA, kB));
    Hit h = trace(*scene, {-0.3f, 5, 0}, {0, -1, 0});
    REQUIRE(closeT(h.t, 5 - yOn(-0.3, -0.5)));
    REQUIRE(angleBetween(Vec3d(h.s.ng), {0.2, yOn(-0.3, -0.5), 0}) < 1e-6);
    // From inside the bite (inside B, outside A - B) upwards: the boundary is B's surface.
    h = trace(*scene, {-0.3f, 0, 0}, {0, 1, 0});
    REQUIRE(h.hit);
    REQUIRE(closeT(h.t, yOn(-0.3, 0.5)));
    Vec3d p(h.s.p);
    REQUIRE(dot(Vec3d(h.s.ng), Vec3d(0.5, 0, 0) - p) > 0);  // towards B's centre: into the bite
    REQUIRE(angleBetween(Vec3d(h.s.ng), {0.8, -0.6, 0}) < 1e-6);
    REQUIRE(dot(h.s.ns, h.s.ng) > 0.999f);
    // Along the axis: A - B is x in [-1.5, -0.5]; it is left through B's face, normal +x.
    auto c = crossingsOf(*scene->objects[0].shape, {-5, 0, 0}, {1, 0, 0});
    REQUIRE(c.size() == 2);
    REQUIRE(c[0].t == Approx(3.5).epsilon(1e-12));
    REQUIRE(c[1].t == Approx(4.5).epsilon(1e-12));
    REQUIRE_FALSE(c[1].entering);
    REQUIRE(angleBetween(c[1].normal, {1, 0, 0}) < 1e-12);
  }
}

// ((box n sphere) - square drill along y) u far sphere: three levels.
const std::string kBlock = csg("intersection", box({-1, -1, -1}, {1, 1, 1}), sphere({0, 0, 0}, 1.3));
const std::string kDrilled = csg("difference", kBlock, box({-0.3, -2, -0.3}, {0.3, 2, 0.3}));
const std::string kThreeLevels = csg("union", kDrilled, sphere({3, 0, 0}, 0.5));

TEST_CASE("Csg.NestedThreeLevels", "[csg]") {
  auto scene = one(kThreeLevels);
  struct Case {
    Vec3f o, d;
    double t;
    Vec3d n;
  };
  double ys = std::sqrt(1.69 - 0.81 - 0.36);
  Case cases[] = {
      {{0.5f, 5, 0}, {0, -1, 0}, 4, {0, 1, 0}},               // the box's top face
      {{0.9f, 5, 0.6f}, {0, -1, 0}, 5 - ys, {0.9, ys, 0.6}},  // the rounding sphere
      {{0.5f, 0, 5}, {0, 0, -1}, 4, {0, 0, 1}},               // the box's front face
      {{5, 0, 0}, {-1, 0, 0}, 1.5, {1, 0, 0}},                // the far sphere
      {{0, 0, 0}, {0, 0, 1}, 0.3, {0, 0, -1}},                // from inside the drill: its wall
  };
  for (const Case& c : cases) {
    Hit h = trace(*scene, c.o, c.d);
    INFO("ray from " << c.o.x << " " << c.o.y << " " << c.o.z);
    REQUIRE(h.hit);
    REQUIRE(finite(h));
    REQUIRE(closeT(h.t, c.t));
    REQUIRE(angleBetween(Vec3d(h.s.ng), c.n) < 1e-6);
  }
  REQUIRE_FALSE(trace(*scene, {0, 5, 0}, {0, -1, 0}).hit);  // straight through the drill
  // Through the block across the drill: in at z = 1, out into the hole at 0.3, back in at -0.3.
  auto c = crossingsOf(*scene->objects[0].shape, {0, 0, 5}, {0, 0, -1});
  REQUIRE(c.size() == 4);
  double w = double(0.3f);  // box corners are floats in the scene format
  double ts[] = {4, 5 - w, 5 + w, 6}, nz[] = {1, -1, 1, -1};
  for (int i = 0; i < 4; ++i) {
    REQUIRE(c[i].t == Approx(ts[i]).epsilon(1e-12));
    REQUIRE(c[i].entering == (i % 2 == 0));
    REQUIRE(angleBetween(c[i].normal, {0, 0, nz[i]}) < 1e-12);
    // The csg as another plugin sees it (Solid::crossingHit): the point and the normal.
    SurfaceHit h = scene->objects[0].shape->solid()->crossingHit({0, 0, 5}, {0, 0, -1}, c[i]);
    REQUIRE(length(Vec3d(h.p) - Vec3d(0, 0, 5 - ts[i])) < 1e-6);
    REQUIRE(angleBetween(Vec3d(h.ng), {0, 0, nz[i]}) < 1e-6);
  }
}

namespace {

// Random rays aimed at the region [-1.5, 1.5]^3 from a sphere of radius 6, plus rays lying
// in the faces and through the edges of the unit box [-1, 1]^3.
std::vector<std::pair<Vec3f, Vec3f>> probeRays(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::vector<std::pair<Vec3f, Vec3f>> rays;
  for (int i = 0; i < n; ++i) {
    Vec3d from = normalize(Vec3d{g(rng), g(rng), g(rng)}) * 6.0;
    Vec3d to{u(rng), u(rng), u(rng)};
    rays.push_back({Vec3f(from), Vec3f(normalize(to - from))});
  }
  for (float a : {-1.f, 1.f})
    for (float b : {-1.f, -0.5f, 0.f, 1.f}) {
      rays.push_back({{-5, a, b}, {1, 0, 0}});  // in the faces y = +-1
      rays.push_back({{b, -5, a}, {0, 1, 0}});
      rays.push_back({{a, b, -5}, {0, 0, 1}});
    }
  return rays;
}

}  // namespace

TEST_CASE("Csg.CoincidentFacesAEqualsMinusAIsEmpty", "[csg]") {
  const std::string cube = box({-1, -1, -1}, {1, 1, 1});
  const std::string rotated = box({-1, -1, -1}, {1, 1, 1}, ",\"transform\":[{\"rotate\":[1,2,3,37]}]");
  const std::string s = sphere({0.1, -0.2, 0.3}, 1.2);
  std::pair<std::string, std::string> cases[] = {
      {cube, cube},
      {rotated, rotated},
      {s, s},
      {cube, cubeMesh({-1, -1, -1}, {1, 1, 1})},  // the same cube from two different shapes
      {cubeMesh({-1, -1, -1}, {1, 1, 1}), cube}};
  auto rays = probeRays(4000, 7);
  for (auto& [a, b] : cases) {
    auto scene = one(csg("difference", a, b));
    int hits = 0;
    for (auto& [o, d] : rays) hits += trace(*scene, o, d).hit;
    INFO(a << " - " << b);
    REQUIRE(hits == 0);
  }
}

TEST_CASE("Csg.AUnionAEqualsA", "[csg]") {
  // A's own Solid (double) is the reference: the csg's first boundary must be A's first
  // crossing, t to 1e-12 relative, same normal. (Against the box's Embree triangles the
  // results differ only by float rounding, 1e-6, except on silhouette edges.)
  const std::string cube = box({-1, -1, -1}, {1, 1, 1}, ",\"transform\":[{\"rotate\":[1,1,0,20]}]");
  const std::string s = sphere({0.1, -0.2, 0.3}, 1.2);
  auto rays = probeRays(3000, 11);
  for (const std::string& a : {cube, s}) {
    auto plain = shape(a);
    for (const char* op : {"union", "intersection"}) {
      auto scene = one(csg(op, a, a));
      int mismatches = 0, hits = 0;
      for (auto& [o, d] : rays) {
        auto ca = crossingsOf(*plain, Vec3d(o), Vec3d(d));
        auto cu = crossingsOf(*scene->objects[0].shape, Vec3d(o), Vec3d(d));
        INFO("A's crossings: " << ca.size() << ", the first at " << (ca.empty() ? 0 : ca[0].t));
        REQUIRE(ca.size() == cu.size());
        for (size_t i = 0; i < ca.size(); ++i) {
          REQUIRE(std::abs(ca[i].t - cu[i].t) <= 1e-12 * ca[i].t);
          REQUIRE(ca[i].entering == cu[i].entering);
          REQUIRE(angleBetween(ca[i].normal, cu[i].normal) < 1e-12);
        }
        Hit y = trace(*scene, o, d);
        hits += y.hit;
        if (y.hit != !ca.empty()) {
          ++mismatches;
          continue;
        }
        if (!y.hit) continue;
        REQUIRE(finite(y));
        if (y.t != float(ca[0].t) || angleBetween(Vec3d(y.s.ng), ca[0].normal) > 1e-6) ++mismatches;
      }
      INFO(op << " of " << a);
      REQUIRE(hits > 1000);
      REQUIRE(mismatches == 0);
    }
  }
}

TEST_CASE("Csg.FlushCutLeavesNoSkin", "[csg]") {
  // A = [-1,1]^3 minus B = [0,1] x [-2,2] x [-2,2]: B shares A's face x = 1. The result is
  // [-1,0] x [-1,1]^2; any hit with x > 0 would be the zero-thickness skin at x = 1.
  const std::string b = box({0, -2, -2}, {1, 2, 2});
  for (const std::string& a : {box({-1, -1, -1}, {1, 1, 1}), cubeMesh({-1, -1, -1}, {1, 1, 1})}) {
    auto scene = one(csg("difference", a, b));
    auto rays = probeRays(4000, 5);
    int skin = 0, hits = 0;
    for (auto& [o, d] : rays) {
      Hit h = trace(*scene, o, d);
      if (!h.hit) continue;
      ++hits;
      REQUIRE(finite(h));
      if (h.s.p.x > 1e-6f) ++skin;
    }
    INFO(a);
    REQUIRE(hits > 500);
    REQUIRE(skin == 0);
    // Straight at the flush face: the first surface is the cut at x = 0, normal +x.
    Hit h = trace(*scene, {5, 0.2f, -0.4f}, {-1, 0, 0});
    REQUIRE(closeT(h.t, 5));
    REQUIRE(angleBetween(Vec3d(h.s.ng), {1, 0, 0}) < 1e-6);
  }
  // Glued face to face, two boxes are one solid: no inner wall at x = 0.
  auto glued = one(csg("union", box({-1, -1, -1}, {0, 1, 1}), box({0, -1, -1}, {1, 1, 1})));
  auto c = crossingsOf(*glued->objects[0].shape, {-5, 0.3, 0.1}, {1, 0, 0});
  REQUIRE(c.size() == 2);
  REQUIRE(c[1].t == Approx(6).epsilon(1e-12));
}

namespace {

// From random camera hits, a reflected and a refracted ray (ior 1.5) leave the surface,
// offset by pError. Neither may hit the surface it leaves (t below 1e-4 of the object's
// size, with a normal within 2.6 degrees of the one left); a refracted ray is inside a
// closed solid and must find its way out. A hit that close on another leaf's surface is
// geometry, not a self-hit: 1.6e-5 from the rim of a difference, a refracted ray crosses
// the subtracted sphere 2.1e-5 on (found when the test's draws were put in order).
struct SpawnStats {
  int hits = 0, selfHits = 0, trapped = 0, nonFinite = 0;
  float maxOffset = 0;
};

SpawnStats spawnFrom(const Scene& scene, Vec3d centre, double size, uint32_t seed, bool offset = true) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  SpawnStats st;
  for (int i = 0; i < 3000; ++i) {
    Vec3d from = centre + normalize(Vec3d{g(rng), g(rng), g(rng)}) * (4 * size);
    Vec3d to = centre + Vec3d{g(rng), g(rng), g(rng)} * (0.4 * size);
    Vec3f d(normalize(to - from));
    Hit h = trace(scene, Vec3f(from), d);
    if (!h.hit) continue;
    ++st.hits;
    if (!finite(h)) {
      ++st.nonFinite;
      continue;
    }
    Vec3f n = h.s.ng;
    float c = -dot(d, n);
    Vec3f reflected = normalize(d + n * (2 * c));
    float eta = 1 / 1.5f, k = 1 - eta * eta * (1 - c * c);
    Vec3f refracted = normalize(d * eta + n * (eta * c - std::sqrt(k)));
    for (int side = 0; side < 2; ++side) {
      Vec3f w = side == 0 ? reflected : refracted;
      Vec3f o = offset ? offsetRayOrigin(h.s.p, h.s.pError, n, w) : h.s.p;
      st.maxOffset = std::max(st.maxOffset, length(o - h.s.p));
      Hit again = trace(scene, o, w);
      if (again.hit && !finite(again)) ++st.nonFinite;
      if (again.hit && again.t < 1e-4 * size && dot(again.s.ng, n) > 0.999f) ++st.selfHits;
      if (side == 1 && !again.hit) ++st.trapped;
    }
  }
  return st;
}

std::string translated(const std::string& object, Vec3d t) {
  std::ostringstream s;
  s.precision(17);
  s << object.substr(0, object.size() - 1) << ",\"transform\":[{\"translate\":[" << t.x << "," << t.y << ","
    << t.z << "]}]}";
  return s.str();
}

}  // namespace

TEST_CASE("Csg.SpawnedRaysNoSelfHits", "[csg]") {
  for (const std::string& object : {csg("intersection", kA, kB), csg("difference", kA, kB), kDrilled}) {
    auto scene = one(object);
    SpawnStats st = spawnFrom(*scene, {0, 0, 0}, 1, 3);
    INFO(object);
    REQUIRE(st.hits > 1000);
    REQUIRE(st.nonFinite == 0);
    REQUIRE(st.selfHits == 0);
    REQUIRE(st.trapped == 0);
  }
}

TEST_CASE("Csg.FarFromOrigin", "[csg]") {
  // The drilled block and the lens 1e5 units out, by the csg's own transform.
  Vec3d far(1e5, -3e4, 2e4);
  for (const std::string& object : {kDrilled, csg("intersection", kA, kB)}) {
    auto scene = one(translated(object, far));
    SpawnStats st = spawnFrom(*scene, far, 1, 9);
    INFO(object);
    REQUIRE(st.hits > 1000);
    REQUIRE(st.nonFinite == 0);
    REQUIRE(st.selfHits == 0);
    REQUIRE(st.trapped == 0);
    REQUIRE(st.maxOffset < 16 * 0.0078f);  // a few ulps at 1e5 (an ulp is 0.0078)
    // The control: from the raw hit point, spawned rays do hit the surface they leave.
    SpawnStats raw = spawnFrom(*scene, far, 1, 9, false);
    REQUIRE(raw.selfHits + raw.trapped > 0);
  }
  // Analytic: the lens' top at x0 = 0.3 is y = 0.6, from 5 above; t to 4 float ulps, the
  // normal to 1e-6.
  // The float origin is off (0.3, 5, 0) by its rounding: the analytic values use it.
  auto scene = one(translated(csg("intersection", kA, kB), far));
  Vec3f o(far + Vec3d(0.3, 5, 0));
  double x0 = double(o.x) - far.x + 0.5, y0 = double(o.y) - far.y, y = std::sqrt(1 - x0 * x0);
  Hit h = trace(*scene, o, {0, -1, 0});
  REQUIRE(h.hit);
  REQUIRE(closeT(h.t, y0 - y));
  REQUIRE(angleBetween(Vec3d(h.s.ng), {x0, y, 0}) < 1e-6);
  // In double through the Solid view with an exact origin: 1e-9 relative.
  auto c = crossingsOf(*scene->objects[0].shape, far + Vec3d(0.3, 5, 0), {0, -1, 0});
  REQUIRE(c.size() == 2);
  REQUIRE(c[0].t == Approx(4.4).epsilon(1e-9));
  REQUIRE(angleBetween(c[0].normal, {0.8, 0.6, 0}) < 1e-9);
}

TEST_CASE("Csg.GrazingAndTangentRays", "[csg]") {
  auto scene = one(kBlock);
  // 1e-6 rad below the horizon, reaching the top face y = 1 at (0, 1, 0.2) after t = 10.
  double a = 1e-6;
  Vec3d d(std::cos(a), -std::sin(a), 0), p(0, 1, 0.2);
  auto c = crossingsOf(*scene->objects[0].shape, p - d * 10.0, d);
  REQUIRE(c.size() == 2);
  REQUIRE(c[0].t == Approx(10).epsilon(1e-9));
  REQUIRE(angleBetween(c[0].normal, {0, 1, 0}) < 1e-12);
  // Rays tangent to the rounding sphere (r = 1.3) where it pokes out of no face: at
  // (0.9, 0.9, z) the sphere is at |z| = sqrt(1.69 - 1.62); tangent rays and rays 1e-6 rad
  // off either side give finite results and at most two crossings.
  for (double off : {-1e-6, 0.0, 1e-6}) {
    Vec3d q(0.9, 0.9, std::sqrt(1.69 - 1.62)), n = normalize(q);
    Vec3d t = normalize(cross(n, Vec3d(0, 0, 1)));
    Vec3d dir = normalize(t + n * off);
    auto cs = crossingsOf(*scene->objects[0].shape, q - dir * 3.0, dir);
    REQUIRE(cs.size() <= 2);
    for (auto& x : cs) REQUIRE((std::isfinite(x.t) && isFinite(x.normal)));
    Hit h = trace(*scene, Vec3f(q - dir * 3.0), Vec3f(dir));
    if (h.hit) REQUIRE(finite(h));
  }
}

TEST_CASE("Csg.BoxAndMeshSolids", "[csg]") {
  // The box's slabs, transformed: scaled by 2 and moved by (1, 0, 0): [-1, 3] x [-2, 2]^2.
  auto b = shape(box({-1, -1, -1}, {1, 1, 1}, ",\"transform\":[{\"scale\":2},{\"translate\":[1,0,0]}]"));
  auto c = crossingsOf(*b, {-5, 0.5, 0.5}, {1, 0, 0});
  REQUIRE(c.size() == 2);
  REQUIRE(c[0].t == Approx(4).epsilon(1e-15));
  REQUIRE(c[1].t == Approx(8).epsilon(1e-15));
  REQUIRE(angleBetween(c[0].normal, {-1, 0, 0}) < 1e-15);
  c = crossingsOf(*b, {0, 0, 0}, {0, 1, 0});  // from inside: exiting first
  REQUIRE(c.size() == 1);
  REQUIRE_FALSE(c[0].entering);
  REQUIRE(c[0].t == Approx(2).epsilon(1e-15));
  // A mesh cube gives the same crossings, also for a ray exactly through the diagonal of
  // its faces (both triangles of the face report the hit; they count once).
  auto m = shape(cubeMesh({-1, -1, -1}, {3, 3, 3}));
  REQUIRE(m->solid());
  c = crossingsOf(*m, {1, 1, -5}, {0, 0, 1});
  REQUIRE(c.size() == 2);
  REQUIRE(c[0].entering);
  REQUIRE(c[0].t == Approx(4).epsilon(1e-15));
  REQUIRE(c[1].t == Approx(8).epsilon(1e-15));
  REQUIRE(angleBetween(c[1].normal, {0, 0, 1}) < 1e-15);
  // An open mesh (one face missing) and a quad are not solids.
  REQUIRE_FALSE(shape(R"({"type":"mesh","vertices":[0,0,0,1,0,0,0,1,0],"indices":[0,1,2]})")->solid());
  REQUIRE_FALSE(shape(R"({"type":"quad","corner":[0,0,0],"edge_u":[1,0,0],"edge_v":[0,1,0]})")->solid());
}

TEST_CASE("Csg.TreeTransformAndQuadricLeaf", "[csg]") {
  // The lens under a non-uniform scale (2, 1, 1): at x = 0.6 the local x is 0.3, the top is
  // y = 0.6, and the normal is the local (0.8, 0.6, 0) by the inverse transpose: (0.4, 0.6, 0).
  auto lens = one(csg("intersection", kA, kB, ",\"transform\":[{\"scale\":[2,1,1]}]"));
  Hit h = trace(*lens, {0.6f, 5, 0}, {0, -1, 0});
  REQUIRE(h.hit);
  REQUIRE(finite(h));
  REQUIRE(closeT(h.t, 4.4));
  REQUIRE(angleBetween(Vec3d(h.s.ng), {0.4, 0.6, 0}) < 1e-6);
  REQUIRE(std::abs(h.s.p.x - 0.6f) <= h.s.pError.x + 1e-7f);
  // A box drilled by a capped quadric cylinder (plugin quadrics) of radius 0.4 along z.
  auto drilled = one(csg("difference", box({-1, -1, -1}, {1, 1, 1}),
                         R"({"type":"quadric","kind":"cylinder","a":0.4,"b":0.4,"capped":true,
                             "bounds":{"min":[-0.4,-0.4,-2],"max":[0.4,0.4,2]}})"));
  struct Case {
    Vec3f o, d;
    double t;
    Vec3d n;
  };
  Case cases[] = {
      {{0, 0, 0}, {1, 0, 0}, double(0.4f), {-1, 0, 0}},             // from the hole's axis: its wall
      {{0.7f, 0, 0}, {-1, 0, 0}, 0.7f - double(0.4f), {-1, 0, 0}},  // from the metal into the hole
      {{0.7f, 0.1f, 5}, {0, 0, -1}, 4, {0, 0, 1}}};                 // the front face
  for (const Case& c : cases) {
    Hit x = trace(*drilled, c.o, c.d);
    REQUIRE(x.hit);
    REQUIRE(finite(x));
    REQUIRE(std::abs(x.t - c.t) < 1e-6);
    REQUIRE(angleBetween(Vec3d(x.s.ng), c.n) < 1e-6);
  }
  REQUIRE_FALSE(trace(*drilled, {0, 0, 5}, {0, 0, -1}).hit);  // straight through the hole
}

TEST_CASE("Csg.BadInput", "[csg]") {
  REQUIRE_THROWS_WITH(
      one(csg("xor", kA, kB)),
      "test: objects[0].op: expected one of 'union', 'intersection', 'difference', got 'xor'");
  REQUIRE_THROWS_WITH(
      one(csg("union", kA, R"({"type":"quad","corner":[0,0,0],"edge_u":[1,0,0],"edge_v":[0,1,0]})")),
      Catch::StartsWith("test: objects[0].right: 'quad' (quad) is not a closed solid"));
  REQUIRE_THROWS_WITH(
      one(csg("union",
              csg("difference", R"({"type":"mesh","vertices":[0,0,0,1,0,0,0,1,0],"indices":[0,1,2]})", kB),
              kA)),
      Catch::StartsWith(
          "test: objects[0].left.left: 'mesh' (inline mesh (1 triangles)) is not a closed solid"));
  REQUIRE_THROWS_WITH(one(csg("union", kA, R"({"type":"sphere","radius":1,"material":"m"})")),
                      "test: objects[0].right.material: unknown key");
  REQUIRE_THROWS_WITH(one(R"({"type":"csg","op":"union","left":{"type":"sphere"}})"),
                      "test: objects[0].right: missing required key");
}
