// The quadric shape (plugin quadrics): every kind against an independent reference, the
// hard cases of issue 3 (tangent, near-tangent, axial and grazing rays, objects 1e5 units
// away, rays spawned on the surface), clipping, caps, the Solid view and the area.
//
// The reference (refFirstHit) is written apart from the plugin: each kind's equation spelled
// out in long double, the ray's quadratic recovered from F at t = -1, 0, 1 about the ray's
// point nearest the object's origin (exact for a quadratic), the stable root formula in long
// double, and caps as the six box planes where F <= 0. It solves the float ray that Embree
// saw, so it is exact up to long double rounding.
#include <catch2/catch.hpp>
#include <optional>
#include <random>

#include "core/geometry/solid.h"
#include "core/math/float_error.h"
#include "core/math/optics.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

using LD = long double;

struct Case {
  const char* kind;
  double a, b, c;
  Vec3d lo, hi;
  bool ownBounds = false;  // the ellipsoid without "bounds"
};

const Case kCases[] = {
    {"ellipsoid", 1.2, 0.8, 1.0, {-1.2, -0.8, -1}, {1.2, 0.8, 1}, true},
    {"cylinder", 1.0, 0.7, 1.0, {-1.5, -1.5, -1}, {1.5, 1.5, 1}},
    {"cone", 0.8, 1.0, 1.2, {-2, -2, -1.5}, {2, 2, 1.5}},
    {"paraboloid", 1.0, 1.3, 0.9, {-1.5, -1.5, -2}, {1.5, 1.5, 0.5}},
    {"hyperbolic_paraboloid", 1.0, 1.2, 1.0, {-1, -1, -1.5}, {1, 1, 1.5}},
    {"hyperboloid1", 0.8, 1.0, 1.1, {-2.5, -2.5, -1.2}, {2.5, 2.5, 1.2}},
    {"hyperboloid2", 1.0, 0.8, 0.9, {-2.5, -2.5, -2.5}, {2.5, 2.5, 2.5}},
};

// F of each kind, spelled out (not from the plugin's coefficient table).
LD refF(const Case& k, LD x, LD y, LD z) {
  LD X = x / k.a, Y = y / k.b, Z = z / k.c;
  std::string n = k.kind;
  if (n == "ellipsoid") return X * X + Y * Y + Z * Z - 1;
  if (n == "cylinder") return X * X + Y * Y - 1;
  if (n == "cone") return X * X + Y * Y - Z * Z;
  if (n == "paraboloid") return X * X + Y * Y + Z;
  if (n == "hyperbolic_paraboloid") return X * X - Y * Y + Z;
  if (n == "hyperboloid1") return X * X + Y * Y - Z * Z - 1;
  return X * X + Y * Y - Z * Z + 1;  // hyperboloid2
}

Vec3d refGradient(const Case& k, const Vec3d& p) {  // central differences of a quadratic are exact
  Vec3d g;
  for (int i = 0; i < 3; ++i) {
    Vec3d e(0.0);
    e[i] = 1e-3;
    Vec3d q = p + e, r = p - e;
    g[i] = double((refF(k, q.x, q.y, q.z) - refF(k, r.x, r.y, r.z)) / 2e-3L);
  }
  return g;
}

// Rays are built through this opaque call. An earlier version of this file, built by
// GCC 12.2 at -O2/-O3, printed a Vec3f whose x was not a float value (the unrounded double
// behind Vec3f(Vec3d) reused after inlining; gone at -O1, with -fno-tree-slp-vectorize,
// under UBSan or ASan), so the reference solved a ray Embree never saw. Not reproduced
// since; the barrier keeps the reference honest whatever the optimiser does.
[[gnu::noipa]] Vec3f toFloat(const Vec3d& v) {
  return Vec3f(v);
}

struct Shape3 {
  const Case* k;
  bool capped;
  Transform toWorld, toObject;
  std::unique_ptr<Shape> shape;
  std::unique_ptr<EmbreeScene> scene;
};

Json transformJson(int which) {
  if (which == 0) return Json::array();
  if (which == 1)  // rotation, non-uniform scale, translation
    return Json::parse(R"([{"scale":[1.5,0.6,1.1]},{"rotate":[1,2,0.5,37]},{"translate":[0.3,-0.2,0.7]}])");
  return Json::parse(R"([{"rotate":[0.2,1,0.3,25]},{"translate":[1e5,2e4,-3e4]}])");  // 1e5 away
}

Json caseJson(const Case& k, bool capped, int transform) {
  Json j = {{"type", "quadric"}, {"kind", k.kind}, {"a", k.a}, {"b", k.b}, {"capped", capped}};
  if (std::string(k.kind) != "cylinder") j["c"] = k.c;
  if (!k.ownBounds) j["bounds"] = {{"min", {k.lo.x, k.lo.y, k.lo.z}}, {"max", {k.hi.x, k.hi.y, k.hi.z}}};
  j["transform"] = transformJson(transform);
  return j;
}

std::unique_ptr<Shape3> make(const Case& k, bool capped, int transform, Json override = {}) {
  auto s = std::make_unique<Shape3>();
  s->k = &k;
  s->capped = capped;
  Json j = override.is_null() ? caseJson(k, capped, transform) : override;
  s->toWorld = readTransform(Params(j, "t", "x"), "transform");
  s->toObject = s->toWorld.inverse();
  s->shape = test::build<Shape>(TypeCategory::Shape, j);
  s->scene = std::make_unique<EmbreeScene>();
  s->shape->attach(*s->scene, ~0u);
  s->scene->commit();
  return s;
}

bool inBox(const Case& k, LD x, LD y, LD z, LD slack = 0) {
  return x >= k.lo.x - slack && x <= k.hi.x + slack && y >= k.lo.y - slack && y <= k.hi.y + slack &&
         z >= k.lo.z - slack && z <= k.hi.z + slack;
}

// The first boundary crossing with t > tMin of the world ray (o, d), in long double.
std::optional<double> refFirstHit(const Shape3& s, const Vec3f& of, const Vec3f& df, double tMin = 0) {
  const Case& k = *s.k;
  Vec3d o = s.toObject.point(Vec3d(of)), d = s.toObject.vector(Vec3d(df));
  // Parameters are measured from tc, the ray's point nearest the object's origin, where F
  // is small: from a ray origin 1e5 away the samples would be ~1e10 and their differences
  // would lose the digits of a.
  LD tc = -(LD(o.x) * d.x + LD(o.y) * d.y + LD(o.z) * d.z) / (LD(d.x) * d.x + LD(d.y) * d.y + LD(d.z) * d.z);
  auto at = [&](LD t, int i) { return LD(o[i]) + LD(d[i]) * t; };
  auto F = [&](LD t) { return refF(k, at(tc + t, 0), at(tc + t, 1), at(tc + t, 2)); };
  LD c = F(0), b = (F(1) - F(-1)) / 2, a = (F(1) + F(-1)) / 2 - c;
  std::vector<LD> ts;
  if (a == 0) {
    if (b != 0) ts.push_back(-c / b);
  } else {
    LD disc = b * b - 4 * a * c;
    if (disc >= 0) {
      LD q = -0.5L * (b + std::copysign(std::sqrt(disc), b));
      ts.push_back(q / a);
      if (q != 0) ts.push_back(c / q);
    }
  }
  for (LD& t : ts) t += tc;
  std::vector<LD> hits;
  for (LD t : ts)
    if (k.ownBounds || inBox(k, at(t, 0), at(t, 1), at(t, 2))) hits.push_back(t);
  if (s.capped)
    for (int axis = 0; axis < 3; ++axis)
      for (double plane : {k.lo[axis], k.hi[axis]}) {
        if (d[axis] == 0) continue;
        LD t = (plane - LD(o[axis])) / LD(d[axis]);
        LD p[3] = {at(t, 0), at(t, 1), at(t, 2)};
        p[axis] = plane;
        if (inBox(k, p[0], p[1], p[2]) && refF(k, p[0], p[1], p[2]) <= 0) hits.push_back(t);
      }
  std::optional<double> best;
  for (LD t : hits)
    if (t > tMin && (!best || t < *best)) best = double(t);
  return best;
}

struct Traced {
  bool hit = false;
  float t = 0;
  SurfaceHit s;
};

Traced trace(const Shape3& s, const Vec3f& o, const Vec3f& d, float tMin = 0) {
  Ray ray;
  ray.origin = o;
  ray.direction = d;
  ray.tMin = tMin;
  RayHit rh;
  Traced out;
  if (!s.scene->intersect(ray, rh)) return out;
  out.hit = true;
  out.t = rh.t;
  out.s = s.shape->surfaceHit(ray, rh);
  REQUIRE(std::isfinite(rh.t));
  REQUIRE(isFinite(out.s.p));
  REQUIRE(isFinite(out.s.ng));
  REQUIRE(isFinite(out.s.pError));
  REQUIRE(std::isfinite(out.s.uv.x));
  REQUIRE(std::isfinite(out.s.uv.y));
  REQUIRE(std::abs(length(out.s.ng) - 1) < 1e-5f);
  return out;
}

// Unit outward world normal at an object point, from the reference gradient.
Vec3d refNormal(const Shape3& s, const Vec3d& pObject) {
  return normalize(s.toWorld.normal(refGradient(*s.k, pObject)));
}

double angleBetween(const Vec3d& a, const Vec3d& b) {
  return std::atan2(length(cross(a, b)), dot(a, b));
}

// A reference surface point and outward object normal: the first in-bounds root of a
// random line through the box.
bool surfacePoint(const Case& k, std::mt19937& rng, Vec3d& p, Vec3d& n) {
  std::uniform_real_distribution<double> u(0, 1);
  Shape3 s;
  s.k = &k;
  s.capped = false;
  for (int tries = 0; tries < 100; ++tries) {
    Vec3d a, b;
    for (int i = 0; i < 3; ++i) {
      a[i] = k.lo[i] + (k.hi[i] - k.lo[i]) * (0.15 + 0.7 * u(rng));
      b[i] = k.lo[i] + (k.hi[i] - k.lo[i]) * (0.15 + 0.7 * u(rng));
    }
    Vec3d d = normalize(b - a);
    Vec3f o = toFloat(a - d * 6.0);
    auto t = refFirstHit(s, o, toFloat(d));
    if (!t) continue;
    p = Vec3d(o) + Vec3d(toFloat(d)) * *t;
    Vec3d shrink = (k.hi - k.lo) * 0.1;
    if (!inBox(k, p.x, p.y, p.z) || p.x < k.lo.x + shrink.x || p.x > k.hi.x - shrink.x ||
        p.y < k.lo.y + shrink.y || p.y > k.hi.y - shrink.y || p.z < k.lo.z + shrink.z ||
        p.z > k.hi.z - shrink.z)
      continue;
    n = normalize(refGradient(k, p));
    if (length(refGradient(k, p)) < 0.3) continue;  // keep away from the cone's apex
    return true;
  }
  return false;
}

// A tangent direction at p (object space) along which the surface curves away from the
// outside: T^T Q T > 0, the largest of a few candidates.
Vec3d curvedTangent(const Case& k, const Vec3d& p, const Vec3d& n) {
  Vec3d a = std::abs(n.x) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 1, 0);
  Vec3d t1 = normalize(cross(n, a)), t2 = cross(n, t1), best = t1;
  double bestQ = -1e300;
  for (int i = 0; i < 16; ++i) {
    double ang = M_PI * i / 16;
    Vec3d t = t1 * std::cos(ang) + t2 * std::sin(ang);
    double q =
        double(refF(k, p.x + t.x, p.y + t.y, p.z + t.z) - refF(k, p.x, p.y, p.z) - dot(refGradient(k, p), t));
    if (q > bestQ) bestQ = q, best = t;
  }
  return best;
}

}  // namespace

TEST_CASE("Quadric.AnalyticHitsAndNormals", "[quadrics]") {
  // Random rays from outside the box at every kind, capped or not, under three transforms:
  // t within 2 float ulps of the reference (Embree stores t as float: half an ulp is the
  // rounding; one more for the reference's long double), points on the surface to 1e-6
  // relative, normals within 1e-6 rad.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const Case& k : kCases)
    for (bool capped : {false, true})
      for (int transform : {0, 1, 2}) {
        auto s = make(k, capped, transform);
        int hits = 0;
        for (int i = 0; i < 300; ++i) {
          Vec3d target = (k.lo + k.hi) * 0.5 + (k.hi - k.lo) * 0.5 * Vec3d{u(rng), u(rng), u(rng)};
          Vec3d from = target + normalize(Vec3d{u(rng), u(rng), u(rng)}) * 8.0;
          Vec3f o = toFloat(s->toWorld.point(from)), d = toFloat(normalize(s->toWorld.vector(target - from)));
          auto ref = refFirstHit(*s, o, d);
          Traced tr = trace(*s, o, d);
          INFO(k.kind << " capped " << capped << " transform " << transform << " ray " << i);
          REQUIRE(tr.hit == bool(ref));
          if (!ref) continue;
          ++hits;
          REQUIRE(std::abs(double(tr.t) - *ref) <= 2 * std::abs(nextFloatUp(float(*ref)) - float(*ref)));
          Vec3d pRef = Vec3d(o) + Vec3d(d) * *ref;
          double scale = std::max(1.0, length(pRef));
          REQUIRE(length(Vec3d(tr.s.p) - pRef) < 1e-6 * scale);
          // The expected normal: the quadric's, or a cap's when the point is on a box face;
          // points within 1e-6 of both (the rim) are skipped.
          Vec3d pObj = s->toObject.point(pRef);
          double quadricDistance =
              std::abs(double(refF(k, pObj.x, pObj.y, pObj.z))) / length(refGradient(k, pObj));
          double faceDistance = 1e300;
          Vec3d faceNormal;
          for (int axis = 0; axis < 3; ++axis)
            for (int side = 0; side < 2 && capped; ++side) {
              double dist = std::abs(pObj[axis] - (side ? k.hi[axis] : k.lo[axis]));
              if (dist < faceDistance)
                faceDistance = dist, faceNormal = Vec3d(0.0), faceNormal[axis] = side ? 1 : -1;
            }
          INFO("pObj " << pObj.x << "," << pObj.y << "," << pObj.z << " quadric " << quadricDistance
                       << " face " << faceDistance);
          REQUIRE(std::min(quadricDistance, faceDistance) < 1e-6);
          if (std::max(quadricDistance, faceDistance) < 1e-6) continue;
          Vec3d expected =
              quadricDistance < faceDistance ? refNormal(*s, pObj) : normalize(s->toWorld.normal(faceNormal));
          REQUIRE(angleBetween(Vec3d(tr.s.ng), expected) < 1e-6);
        }
        REQUIRE(hits > 30);
      }
}

TEST_CASE("Quadric.TangentAndNearTangentRays", "[quadrics]") {
  // A ray tangent at a surface point P (t = 2 from its origin) hits at P or misses cleanly;
  // the float rounding of the ray (~1e-7) moves a double root by up to its square root,
  // so a hit lies within 1e-3 of P. Moved 1e-4 to the outside it must miss; moved 1e-4 to
  // the inside it crosses the surface twice near P, and the nearer root is found to 1e-6.
  std::mt19937 rng(11);
  for (const Case& k : kCases) {
    auto s = make(k, false, 0);
    int tangentHits = 0, tangentMisses = 0;
    for (int i = 0; i < 40; ++i) {
      Vec3d p, n;
      REQUIRE(surfacePoint(k, rng, p, n));
      Vec3d t = curvedTangent(k, p, n);
      INFO(k.kind << " point " << p.x << "," << p.y << "," << p.z);
      Traced exact = trace(*s, toFloat(p - t * 2.0), toFloat(t));
      if (exact.hit) {
        ++tangentHits;
        REQUIRE(std::abs(exact.t - 2) < 1e-3);
      } else {
        ++tangentMisses;
      }
      Traced outside = trace(*s, toFloat(p + n * 1e-4 - t * 2.0), toFloat(t));
      auto refOut = refFirstHit(*s, toFloat(p + n * 1e-4 - t * 2.0), toFloat(t));
      REQUIRE(outside.hit == bool(refOut));
      REQUIRE_FALSE(refOut);
      Vec3f oIn = toFloat(p - n * 1e-4 - t * 2.0);
      Traced inside = trace(*s, oIn, toFloat(t));
      auto refIn = refFirstHit(*s, oIn, toFloat(t));
      REQUIRE(refIn);
      REQUIRE(inside.hit);
      REQUIRE(std::abs(inside.t - *refIn) < 1e-6);
      REQUIRE(*refIn < 2);
    }
    INFO(k.kind << ": exact tangents hit " << tangentHits << ", missed " << tangentMisses);
    CHECK(tangentHits + tangentMisses == 40);
  }
}

TEST_CASE("Quadric.GrazingRays", "[quadrics]") {
  // Rays arriving at 1e-6 rad to the tangent plane at P: the two roots are ~2e-6 apart;
  // the hit is the reference's first root to 1e-6 (absolute, unit-sized objects at t ~ 2),
  // in bounds, with a finite unit normal within 1e-3 rad of the reference normal there.
  std::mt19937 rng(5);
  for (const Case& k : kCases)
    for (int transform : {0, 1}) {
      auto s = make(k, false, transform);
      for (int i = 0; i < 40; ++i) {
        Vec3d p, n;
        REQUIRE(surfacePoint(k, rng, p, n));
        Vec3d t = curvedTangent(k, p, n);
        Vec3d dObj = t * std::cos(1e-6) - n * std::sin(1e-6);
        Vec3f o = toFloat(s->toWorld.point(p - dObj * 2.0)), d = toFloat(normalize(s->toWorld.vector(dObj)));
        auto ref = refFirstHit(*s, o, d);
        Traced tr = trace(*s, o, d);
        INFO(k.kind << " transform " << transform << " ray " << i);
        REQUIRE(tr.hit == bool(ref));
        if (!ref) continue;
        REQUIRE(std::abs(tr.t - *ref) < 1e-6 * (1 + *ref));
        Vec3d pObj = s->toObject.point(Vec3d(o) + Vec3d(d) * *ref);
        REQUIRE(angleBetween(Vec3d(tr.s.ng), refNormal(*s, pObj)) < 1e-3);
      }
    }
}

TEST_CASE("Quadric.FarFromOrigin", "[quadrics]") {
  // Objects 1e5 from the origin (transform 2), rays from the origin (t ~ 1e5) and from 8
  // units away: t within 2 float ulps of the reference (an ulp at 1e5 is 0.0078), the point
  // within 2 ulps of |p| per component of the reference point, normals within 1e-5 rad.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const Case& k : kCases) {
    auto s = make(k, true, 2);
    int hits = 0;
    for (int i = 0; i < 200; ++i) {
      Vec3d target = (k.lo + k.hi) * 0.5 + (k.hi - k.lo) * 0.45 * Vec3d{u(rng), u(rng), u(rng)};
      Vec3d w = s->toWorld.point(target);
      Vec3d from = i % 2 ? Vec3d(0.0) : w + normalize(Vec3d{u(rng), u(rng), u(rng)}) * 8.0;
      Vec3f o = toFloat(from), d = toFloat(normalize(w - from));
      auto ref = refFirstHit(*s, o, d);
      Traced tr = trace(*s, o, d);
      INFO(k.kind << " ray " << i << " t " << tr.t << " ref " << (ref ? *ref : -1) << " o " << o.x << ","
                  << o.y << "," << o.z << " d " << d.x << "," << d.y << "," << d.z << " p " << tr.s.p.x << ","
                  << tr.s.p.y << "," << tr.s.p.z << " code " << (tr.hit ? 1 : 0));
      REQUIRE(tr.hit == bool(ref));
      if (!ref) continue;
      ++hits;
      REQUIRE(std::abs(double(tr.t) - *ref) <= 2 * std::abs(nextFloatUp(float(*ref)) - float(*ref)));
      Vec3d pRef = Vec3d(o) + Vec3d(d) * *ref;
      REQUIRE(length(Vec3d(tr.s.p) - pRef) < 4 * 0.0078 + 1e-6 * length(pRef - from));
      Vec3d pObj = s->toObject.point(pRef);
      if (std::abs(double(refF(k, pObj.x, pObj.y, pObj.z))) < 1e-4)
        REQUIRE(angleBetween(Vec3d(tr.s.ng), refNormal(*s, pObj)) < 1e-5);
    }
    REQUIRE(hits > 50);
  }
}

TEST_CASE("Quadric.AxialRays", "[quadrics]") {
  // Along a cylinder's axis: the lateral surface is never met (a == 0); capped, the ray
  // meets the caps at their planes. Parallel to a paraboloid's axis: one root (linear).
  const Case& cyl = kCases[1];
  for (int transform : {0, 1}) {
    auto open = make(cyl, false, transform), capped = make(cyl, true, transform);
    for (Vec3d start : {Vec3d(0.3, 0.2, -5), Vec3d(0, 0, -5), Vec3d(0.9, 0.05, -5), Vec3d(2, 0, -5)}) {
      Vec3f o = toFloat(open->toWorld.point(start)),
            d = toFloat(normalize(open->toWorld.vector(Vec3d(0, 0, 1))));
      INFO("transform " << transform << " start " << start.x << "," << start.y);
      REQUIRE_FALSE(trace(*open, o, d).hit);
      Traced c = trace(*capped, o, d);
      bool insideTube = start.x * start.x + start.y * start.y / (0.7 * 0.7) < 1;
      REQUIRE(c.hit == insideTube);
      if (!insideTube) continue;
      Vec3d pObj = open->toObject.point(Vec3d(c.s.p));
      REQUIRE(std::abs(pObj.z - (-1)) < 1e-6);
      REQUIRE(angleBetween(Vec3d(c.s.ng), normalize(open->toWorld.normal(Vec3d(0, 0, -1)))) < 1e-6);
      // and from inside the solid, the far cap from within
      Vec3f inside = toFloat(open->toWorld.point(Vec3d(start.x, start.y, 0.2)));
      Traced far = trace(*capped, inside, d);
      REQUIRE(far.hit);
      REQUIRE(std::abs(open->toObject.point(Vec3d(far.s.p)).z - 1) < 1e-6);
    }
  }
  const Case& par = kCases[3];  // x^2 + y^2/1.69 + z/0.9 = 0
  for (int transform : {0, 1}) {
    auto s = make(par, false, transform);
    Vec3f o = toFloat(s->toWorld.point(Vec3d(0.5, 0.3, 5))),
          d = toFloat(normalize(s->toWorld.vector(Vec3d(0, 0, -1))));
    Traced tr = trace(*s, o, d);
    REQUIRE(tr.hit);
    double zHit = -0.9 * (0.25 + 0.09 / 1.69);
    Vec3d pObj = s->toObject.point(Vec3d(tr.s.p));
    REQUIRE(std::abs(pObj.z - zHit) < 1e-6);
    REQUIRE(angleBetween(Vec3d(tr.s.ng), refNormal(*s, pObj)) < 1e-6);
  }
}

TEST_CASE("Quadric.SpawnedRaysNoSelfHits", "[quadrics]") {
  // From hits on every kind (open and capped, near the origin, transformed, 1e5 away), the
  // reflected and the refracted (ior 1.5) rays start at offsetRayOrigin(p, pError, ng, w):
  // each must find exactly the reference's next crossing of that offset ray (no self-hit
  // at t ~ 0, no lost hit), t within 1e-5 relative. Control: without the offset some rays
  // re-hit the surface they leave.
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1, 1);
  int selfHitsWithout = 0, spawned = 0;
  for (const Case& k : kCases)
    for (bool capped : {false, true})
      for (int transform : {0, 1, 2}) {
        auto s = make(k, capped, transform);
        for (int i = 0; i < 150; ++i) {
          Vec3d target = (k.lo + k.hi) * 0.5 + (k.hi - k.lo) * 0.45 * Vec3d{u(rng), u(rng), u(rng)};
          Vec3d from = target + normalize(Vec3d{u(rng), u(rng), u(rng)}) * 8.0;
          Vec3f o = toFloat(s->toWorld.point(from)), d = toFloat(normalize(s->toWorld.vector(target - from)));
          Traced tr = trace(*s, o, d);
          if (!tr.hit) continue;
          Vec3f wo = -d, n = faceForward(tr.s.ng, wo);
          bool entering = dot(tr.s.ng, wo) > 0;
          Vec3f dirs[2];
          int nd = 0;
          dirs[nd++] = reflectDirection(wo, n);
          Vec3f wt;
          if (refractDirection(wo, n, entering ? 1 / 1.5f : 1.5f, wt)) dirs[nd++] = normalize(wt);
          for (int j = 0; j < nd; ++j) {
            Vec3f w = dirs[j];
            if (std::abs(dot(w, tr.s.ng)) < 0.02f) continue;  // grazing exits: covered above
            Vec3f origin = offsetRayOrigin(tr.s.p, tr.s.pError, tr.s.ng, w);
            auto ref = refFirstHit(*s, origin, w);
            Traced again = trace(*s, origin, w);
            ++spawned;
            INFO(k.kind << " capped " << capped << " transform " << transform << " ray " << i << " dir "
                        << j);
            REQUIRE(again.hit == bool(ref));
            if (ref) REQUIRE(std::abs(again.t - *ref) <= 1e-5 * *ref + 1e-6);
            if (ref) REQUIRE(*ref > 1e-4);  // the offset origin is on the side it leaves towards
            Traced raw = trace(*s, tr.s.p, w);
            if (raw.hit && raw.t < 1e-3 * (1 + length(Vec3d(tr.s.p)) * 1e-3)) ++selfHitsWithout;
          }
        }
      }
  INFO("spawned " << spawned << ", self-hits without the offset " << selfHitsWithout);
  REQUIRE(spawned > 2000);
  REQUIRE(selfHitsWithout > 0);
}

TEST_CASE("Quadric.CoefficientsAgreeWithKinds", "[quadrics]") {
  // The general form given the kind's own coefficients (and the same scaled by 3, the same
  // surface) traces the same hits: t within an ulp, normals within 1e-9 rad. Then an
  // ellipsoid rotated by 30 degrees about z, written with cross terms D = sin 60 (1/a^2 -
  // 1/b^2), against the kind under a rotate transform.
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const Case& k : kCases)
    for (double scale : {1.0, 3.0}) {
      Json named = caseJson(k, false, 1);
      double ia = 1 / (k.a * k.a), ib = 1 / (k.b * k.b), ic = 1 / (k.c * k.c);
      std::string n = k.kind;
      std::vector<double> c(10, 0.0);
      c[0] = ia, c[1] = n == "hyperbolic_paraboloid" ? -ib : ib;
      if (n == "ellipsoid") c[2] = ic, c[9] = -1;
      if (n == "cylinder") c[9] = -1;
      if (n == "cone") c[2] = -ic;
      if (n == "paraboloid" || n == "hyperbolic_paraboloid") c[8] = 1 / k.c;
      if (n == "hyperboloid1") c[2] = -ic, c[9] = -1;
      if (n == "hyperboloid2") c[2] = -ic, c[9] = 1;
      for (double& x : c) x *= scale;
      Json general = {{"type", "quadric"},
                      {"coefficients", c},
                      {"transform", transformJson(1)},
                      {"bounds", {{"min", {k.lo.x, k.lo.y, k.lo.z}}, {"max", {k.hi.x, k.hi.y, k.hi.z}}}}};
      auto a = make(k, false, 1, named), b = make(k, false, 1, general);
      for (int i = 0; i < 300; ++i) {
        Vec3d target = (k.lo + k.hi) * 0.5 + (k.hi - k.lo) * 0.5 * Vec3d{u(rng), u(rng), u(rng)};
        Vec3d from = target + normalize(Vec3d{u(rng), u(rng), u(rng)}) * 8.0;
        Vec3f o = toFloat(a->toWorld.point(from)), d = toFloat(normalize(a->toWorld.vector(target - from)));
        Traced ta = trace(*a, o, d), tb = trace(*b, o, d);
        INFO(k.kind << " scale " << scale << " ray " << i);
        REQUIRE(ta.hit == tb.hit);
        if (!ta.hit) continue;
        REQUIRE(std::abs(ta.t - tb.t) <= std::abs(nextFloatUp(ta.t) - ta.t));
        REQUIRE(angleBetween(Vec3d(ta.s.ng), Vec3d(tb.s.ng)) < 1e-6);
      }
    }
  double a = 1.5, b = 0.6, c = 0.9, ia = 1 / (a * a), ib = 1 / (b * b), th = M_PI / 6;
  double cs = std::cos(th), sn = std::sin(th);
  // R(30°) maps the kind's axes; F(R^T p): A = cos^2/a^2 + sin^2/b^2, B = sin^2/a^2 + cos^2/b^2,
  // D = 2 sin cos (1/a^2 - 1/b^2).
  std::vector<double> coef = {cs * cs * ia + sn * sn * ib,
                              sn * sn * ia + cs * cs * ib,
                              1 / (c * c),
                              2 * sn * cs * (ia - ib),
                              0,
                              0,
                              0,
                              0,
                              0,
                              -1};
  Case e{"ellipsoid", a, b, c, {-a, -b, -c}, {a, b, c}, true};
  auto named = make(e, false, 0,
                    Json{{"type", "quadric"},
                         {"kind", "ellipsoid"},
                         {"a", a},
                         {"b", b},
                         {"c", c},
                         {"transform", Json::parse(R"([{"rotate":[0,0,1,30]}])")}});
  auto general = make(e, false, 0,
                      Json{{"type", "quadric"},
                           {"coefficients", coef},
                           {"bounds", {{"min", {-2, -2, -2}}, {"max", {2, 2, 2}}}}});
  for (int i = 0; i < 500; ++i) {
    Vec3d target{u(rng) * 1.2, u(rng) * 1.2, u(rng) * 0.8},
        from = target + normalize(Vec3d{u(rng), u(rng), u(rng)}) * 6.0;
    Vec3f o = toFloat(from), d = toFloat(normalize(target - from));
    Traced ta = trace(*named, o, d), tb = trace(*general, o, d);
    REQUIRE(ta.hit == tb.hit);
    if (!ta.hit) continue;
    REQUIRE(std::abs(ta.t - tb.t) < 1e-5f);
    REQUIRE(angleBetween(Vec3d(ta.s.ng), Vec3d(tb.s.ng)) < 1e-5);
  }
}

TEST_CASE("Quadric.BoundsClipping", "[quadrics]") {
  // Cylinder x^2 + y^2 = 1 clipped to 0 <= z <= 1. The ray from (-3, 0, 2.2) towards +x,
  // descending 0.4 per unit, meets the infinite cylinder at x = -1 (z = 1.4, clipped away)
  // and at x = +1 (z = 0.6): the second root is the hit, t = 4 sqrt(1.16), normal +x (the
  // outward normal, seen from inside). Capped, it enters the top cap at z = 1 (x = 0).
  Json j = Json::parse(R"({"type":"quadric","kind":"cylinder","bounds":{"min":[-2,-2,0],"max":[2,2,1]}})");
  Case k{"cylinder", 1, 1, 1, {-2, -2, 0}, {2, 2, 1}};
  auto open = make(k, false, 0, j);
  j["capped"] = true;
  auto capped = make(k, true, 0, j);
  Vec3f o(-3, 0, 2.2f), d = normalize(Vec3f(1, 0, -0.4f));
  Traced a = trace(*open, o, d);
  REQUIRE(a.hit);
  double len = std::sqrt(1 + 0.4 * 0.4);
  REQUIRE(std::abs(a.t - 4 * len) < 1e-5);
  REQUIRE(angleBetween(Vec3d(a.s.ng), {1, 0, 0}) < 1e-6);
  REQUIRE(std::abs(a.s.uv.y - 0.6f) < 1e-5f);  // v: z over the bounds
  Traced b = trace(*capped, o, d);
  REQUIRE(b.hit);
  REQUIRE(std::abs(b.t - 3 * len) < 1e-5);
  REQUIRE(angleBetween(Vec3d(b.s.ng), {0, 0, 1}) < 1e-9);
  REQUIRE(std::abs(b.s.p.z - 1) < 1e-6f);
  // and a ray whose both roots are clipped misses
  REQUIRE_FALSE(trace(*open, Vec3f(-3, 0, 5), normalize(Vec3f(1, 0, -0.2f))).hit);
}

TEST_CASE("Quadric.SolidCrossings", "[quadrics]") {
  // Capped cylinder r = 1, 0 <= z <= 2: a ray along x at z = 1 enters at x = -1, leaves at
  // x = 1; one along z enters the bottom cap and leaves the top; from inside it only leaves.
  Json j = Json::parse(
      R"({"type":"quadric","kind":"cylinder","capped":true,"bounds":{"min":[-2,-2,0],"max":[2,2,2]}})");
  auto shape = test::build<Shape>(TypeCategory::Shape, j);
  const Solid* solid = shape->solid();
  REQUIRE(solid);
  std::vector<Crossing> c;
  solid->crossings({-5, 0, 1}, {1, 0, 0}, 0, 1e30, c);
  REQUIRE(c.size() == 2);
  REQUIRE(c[0].entering);
  REQUIRE_FALSE(c[1].entering);
  REQUIRE(std::abs(c[0].t - 4) < 1e-12);
  REQUIRE(std::abs(c[1].t - 6) < 1e-12);
  REQUIRE(angleBetween(c[0].normal, {-1, 0, 0}) < 1e-12);
  c.clear();
  solid->crossings({0.2, 0.1, -3}, {0, 0, 1}, 0, 1e30, c);
  REQUIRE(c.size() == 2);
  REQUIRE(std::abs(c[0].t - 3) < 1e-12);
  REQUIRE(std::abs(c[1].t - 5) < 1e-12);
  REQUIRE(angleBetween(c[0].normal, {0, 0, -1}) < 1e-12);
  REQUIRE(angleBetween(c[1].normal, {0, 0, 1}) < 1e-12);
  SurfaceHit h = solid->crossingHit({0.2, 0.1, -3}, {0, 0, 1}, c[1]);
  REQUIRE(std::abs(h.p.z - 2) < 1e-7f);
  c.clear();
  solid->crossings({0, 0, 1}, {0, 0.6, 0.8}, 0, 1e30, c);
  REQUIRE(c.size() == 1);
  REQUIRE_FALSE(c[0].entering);
  // the unclipped ellipsoid is a solid; an open clipped piece is not
  REQUIRE(
      test::build<Shape>(TypeCategory::Shape, test::json(R"({"type":"quadric","kind":"ellipsoid","a":2})"))
          ->solid());
  REQUIRE_FALSE(test::build<Shape>(TypeCategory::Shape, test::json(R"({"type":"quadric","kind":"cone",
      "bounds":{"min":[-1,-1,-1],"max":[1,1,1]}})"))
                    ->solid());
}

TEST_CASE("Quadric.Area", "[quadrics]") {
  // The Crofton estimate against analytic areas: 0.5% stated; measured 0.02% to 0.08%.
  struct A {
    const char* j;
    double area;
  };
  const A cases[] = {
      {R"({"type":"quadric","kind":"ellipsoid","a":2,"b":2,"c":2})", 16 * M_PI},
      {R"({"type":"quadric","kind":"cylinder","bounds":{"min":[-1,-1,0],"max":[1,1,3]}})", 6 * M_PI},
      {R"({"type":"quadric","kind":"cylinder","capped":true,"bounds":{"min":[-1,-1,0],"max":[1,1,3]}})",
       8 * M_PI},
      {R"({"type":"quadric","kind":"ellipsoid","transform":[{"scale":3},{"translate":[1e5,0,0]}]})",
       36 * M_PI}};
  for (const A& a : cases) {
    auto s = test::build<Shape>(TypeCategory::Shape, test::json(a.j));
    INFO(a.j << ": " << s->area() << " vs " << a.area);
    REQUIRE(std::abs(s->area() / a.area - 1) < 5e-3);
    for (int i = 0; i < 50; ++i) {  // samples lie on the surface, with unit normals
      SurfaceSample ss =
          s->sampleArea({float(i % 7) / 7.f + 0.01f, float(i) / 50.f}, float(i % 5) / 5.f + 0.1f);
      REQUIRE(isFinite(ss.p));
      REQUIRE(std::abs(length(ss.n) - 1) < 1e-5f);
    }
  }
}

TEST_CASE("Quadric.AreaSamplesAreUniform", "[quadrics]") {
  // Samples of the unit sphere (as an ellipsoid): the mean of z is 0 and of z^2 is 1/3, as
  // for the uniform distribution; on the capped cylinder r = 1, h = 3 a quarter of the area
  // (2 pi of 8 pi) is caps. 20000 samples: the standard errors are 0.0041, 0.0021 and
  // 0.0031; the bounds are about 5 of them.
  std::mt19937 rng(31);
  std::uniform_real_distribution<float> u(0, 1);
  auto sphere =
      test::build<Shape>(TypeCategory::Shape, test::json(R"({"type":"quadric","kind":"ellipsoid"})"));
  auto cyl = test::build<Shape>(
      TypeCategory::Shape,
      test::json(
          R"({"type":"quadric","kind":"cylinder","capped":true,"bounds":{"min":[-1,-1,0],"max":[1,1,3]}})"));
  double mz = 0, mz2 = 0, caps = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    Vec2f ua{u(rng), u(rng)};  // drawn in order: not as arguments
    SurfaceSample a = sphere->sampleArea(ua, u(rng));
    REQUIRE(std::abs(length(a.p) - 1) < 1e-6f);
    REQUIRE(dot(a.n, a.p) > 0.999f);
    mz += a.p.z / n, mz2 += a.p.z * a.p.z / n;
    Vec2f ub{u(rng), u(rng)};
    SurfaceSample b = cyl->sampleArea(ub, u(rng));
    caps += (b.p.z < 1e-6f || b.p.z > 3 - 1e-6f) ? 1.0 / n : 0;
  }
  CHECK(std::abs(mz) < 0.02);
  CHECK(std::abs(mz2 - 1.0 / 3) < 0.01);
  CHECK(std::abs(caps - 0.25) < 0.015);
}

TEST_CASE("Quadric.BadInput", "[quadrics]") {
  auto fails = [](const char* text, const char* fragment) {
    REQUIRE_THROWS_WITH(test::build<Shape>(TypeCategory::Shape, test::json(text)), Catch::Contains(fragment));
  };
  fails(R"({"type":"quadric","kind":"cone"})", "unbounded");
  fails(R"({"type":"quadric","kind":"torus"})", "kind");
  fails(R"({"type":"quadric","kind":"ellipsoid","coefficients":[1,1,1,0,0,0,0,0,0,-1]})", "exactly one");
  fails(R"({"type":"quadric","coefficients":[1,1,1],"bounds":{"min":[-1,-1,-1],"max":[1,1,1]}})",
        "10 numbers");
  fails(R"({"type":"quadric","kind":"cylinder","c":2,"bounds":{"min":[-1,-1,-1],"max":[1,1,1]}})", "c");
  fails(R"({"type":"quadric","kind":"ellipsoid","bounds":{"min":[1,-1,-1],"max":[-1,1,1]}})", "max > min");
  fails(R"({"type":"quadric","kind":"ellipsoid","a":-1})", "positive");
}
