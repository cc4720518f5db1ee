// Plugin algebraic: "torus" and "algebraic" against analytic values. Rays along the axes
// through the tube, through the hole, tangent to the inner ring and to the outer equator,
// grazing at 1e-6 rad, the torus 1e5 units from the origin, rays spawned on the surface
// (reflection and refraction, no self-hits), the algebraic sphere and torus against the
// dedicated shapes, a degree-8 surface, bad input, and the float control of the solver.
// Tolerances are stated at each check: the Solid path (double throughout) is held to
// 1e-12 where the root is simple and well separated; Embree reports t as a float, so
// Embree-path distances are held to a few float ulps of t.
#include <catch2/catch.hpp>
#include <random>
#include <sstream>

#include "core/geometry/solid.h"
#include "core/geometry/surface_shape.h"
#include "core/math/float_error.h"
#include "core/math/optics.h"
#include "plugins/algebraic/ray_polynomial.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

constexpr double kR = 1, kr = 0.25;  // the torus defaults
constexpr double kInf = std::numeric_limits<double>::infinity();

using Built = test::AttachedShape;
using test::attach;

std::string translated(const std::string& type, Vec3d c, const std::string& extra = "") {
  std::ostringstream s;
  s.precision(17);
  s << "{\"type\":\"" << type << "\"" << extra << ",\"transform\":[{\"translate\":[" << c.x << "," << c.y
    << "," << c.z << "]}]}";
  return s.str();
}

using test::Hit;

Hit trace(const Built& b, Vec3f o, Vec3f d, float tMin = 0) {
  return test::trace(
      *b.embree, [&](uint32_t) -> const Shape& { return *b.shape; }, o, d, tMin, kCameraRayMask);
}

bool finite(const Hit& h) {
  return std::isfinite(h.t) && isFinite(h.s.p) && isFinite(h.s.pError) && isFinite(h.s.ng) &&
         std::abs(length(h.s.ng) - 1) < 1e-5f;
}

std::vector<Crossing> crossingsOf(const Built& b, Vec3d o, Vec3d d, double tMin = 0) {
  std::vector<Crossing> out;
  b.solid().crossings(o, d, tMin, kInf, out);
  return out;
}

// Exact distance from the torus (R, r about z, centred at the origin) and its normal.
double torusDistance(Vec3d p) {
  return std::hypot(std::hypot(p.x, p.y) - kR, p.z) - kr;
}
Vec3d torusNormal(Vec3d p) {
  double rho = std::hypot(p.x, p.y);
  Vec3d q(p.x * kR / rho, p.y * kR / rho, 0);
  return normalize(p - q);
}
Vec3d torusPoint(double u, double v) {
  return {(kR + kr * std::cos(v)) * std::cos(u), (kR + kr * std::cos(v)) * std::sin(u), kr * std::sin(v)};
}

// Rounds to float out of line. GCC 12.2 at -O2/-O3 (its SLP vectorizer) was seen to drop
// the rounding of a double -> float -> double round trip of an (x, y) pair inside one
// function, so "the same float ray" taken back to double was not the same ray.
[[gnu::noinline]] Vec3f toFloat(const Vec3d& v) {
  return Vec3f(v);
}

double angleBetween(Vec3d a, Vec3d b) {
  return std::atan2(length(cross(a, b)), dot(a, b));
}
bool closeT(float t, double expected) {
  return std::abs(double(t) - expected) <= 4 * 6e-8 * std::abs(expected);
}

}  // namespace

TEST_CASE("Torus.RaysAlongTheAxesThroughTheTube", "[algebraic]") {
  Built b = attach(R"({"type":"torus"})");
  // Along x (and, by symmetry, along any horizontal direction through the axis): hits at
  // x = -R-r, -R+r, R-r, R+r, i.e. t = 3.75, 4.25, 5.75, 6.25 from 5 units away.
  const double expected[4] = {5 - kR - kr, 5 - kR + kr, 5 + kR - kr, 5 + kR + kr};
  for (double angle : {0.0, 30.0, 90.0, 137.0}) {
    double a = angle * M_PI / 180;
    Vec3d d(std::cos(a), std::sin(a), 0);
    std::vector<Crossing> c = crossingsOf(b, -d * 5.0, d);
    REQUIRE(c.size() == 4);
    for (int k = 0; k < 4; ++k) {
      CHECK(std::abs(c[k].t - expected[k]) < 1e-12);
      CHECK(c[k].entering == (k % 2 == 0));
      Vec3d n = (k == 0 || k == 2) ? -d : d;  // outward: away from the tube's centre
      CHECK(angleBetween(c[k].normal, n) < 1e-12);
    }
  }
  Hit h = trace(b, {-5, 0, 0}, {1, 0, 0});
  REQUIRE(h.hit);
  REQUIRE(h.t == 3.75f);  // exact in float
  REQUIRE(std::abs(h.s.p.x + 1.25f) <= 1e-7f);
  REQUIRE(angleBetween(Vec3d(h.s.ng), {-1, 0, 0}) < 1e-7);
  REQUIRE(std::abs(h.s.uv.x - 0.5f) < 1e-7f);  // u: angle pi around z
  REQUIRE(std::abs(h.s.uv.y) < 1e-7f);         // v: the outer equator
  Hit inner = trace(b, {-5, 0, 0}, {1, 0, 0}, 4.0f);
  REQUIRE(inner.hit);
  REQUIRE(inner.t == 4.25f);
  REQUIRE(std::abs(inner.s.uv.y - 0.5f) < 1e-7f);  // v = 1/2 on the inner equator
  // Along z through the tube's centre circle (x = R): z = -r and z = +r.
  std::vector<Crossing> up = crossingsOf(b, {kR, 0, -5}, {0, 0, 1});
  REQUIRE(up.size() == 2);
  REQUIRE(std::abs(up[0].t - (5 - kr)) < 1e-12);
  REQUIRE(std::abs(up[1].t - (5 + kr)) < 1e-12);
  REQUIRE(angleBetween(up[0].normal, {0, 0, -1}) < 1e-12);
  // The top of the tube is v = 1/4.
  Hit top = trace(b, {1, 0, 5}, {0, 0, -1});
  REQUIRE(top.hit);
  REQUIRE(std::abs(top.s.uv.y - 0.25f) < 1e-6f);
}

TEST_CASE("Torus.RaysThroughTheHoleMiss", "[algebraic]") {
  Built b = attach(R"({"type":"torus"})");
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> uni(0, 1);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    // Vertical rays anywhere over the hole (rho < R - r), and the axis itself.
    double rho = i == 0 ? 0 : (kR - kr) * std::sqrt(uni(rng)) * (1 - 1e-6), a = 2 * M_PI * uni(rng);
    hits += trace(b, Vec3f(Vec3d(rho * std::cos(a), rho * std::sin(a), 3)), {0, 0, -1}).hit;
    // Oblique rays through the centre, steeper than the tube's silhouette (slope > r / (R - r)).
    double slope = 0.34 + 3 * uni(rng);
    Vec3d d = normalize(Vec3d(std::cos(a), std::sin(a), -slope));
    hits += trace(b, Vec3f(-d * 4.0), Vec3f(d)).hit;
  }
  REQUIRE(hits == 0);
  // Just inside the inner ring (rho = R - r + 1e-6) the vertical ray clips the tube: two
  // crossings at z = -+sqrt(r^2 - (r - 1e-6)^2), 1.4e-3 apart; just outside it misses.
  double z = std::sqrt(kr * kr - (kr - 1e-6) * (kr - 1e-6));
  std::vector<Crossing> c = crossingsOf(b, {kR - kr + 1e-6, 0, 3}, {0, 0, -1});
  REQUIRE(c.size() == 2);
  REQUIRE(std::abs(c[0].t - (3 - z)) < 1e-9);
  REQUIRE(std::abs(c[1].t - (3 + z)) < 1e-9);
  REQUIRE(crossingsOf(b, {kR - kr - 1e-6, 0, 3}, {0, 0, -1}).empty());
  REQUIRE_FALSE(trace(b, {float(kR - kr - 1e-6), 0, 3}, {0, 0, -1}).hit);
}

TEST_CASE("Torus.TangentToTheInnerRing", "[algebraic]") {
  Built b = attach(R"({"type":"torus"})");
  // (1) In the equatorial plane along y at x = R - r: the ray touches the inner equator
  // circle (radius R - r) at y = 0 from inside the tube, between crossings at
  // y = -+2 sqrt(R r) = -+1 (where rho = R + r). Crossings: enter at t = 4, leave at t = 6;
  // the touch is not a crossing. The closest hit is the entry.
  std::vector<Crossing> c = crossingsOf(b, {kR - kr, -5, 0}, {0, 1, 0});
  REQUIRE(c.size() == 2);
  REQUIRE(std::abs(c[0].t - 4) < 1e-12);
  REQUIRE(c[0].entering);
  REQUIRE(std::abs(c[1].t - 6) < 1e-12);
  REQUIRE_FALSE(c[1].entering);
  Hit h = trace(b, {float(kR - kr), -5, 0}, {0, 1, 0});
  REQUIRE(h.hit);
  REQUIRE(closeT(h.t, 4));
  REQUIRE(finite(h));
  // From inside the tube past the entry, the touch at y = 0 (t = 5) is the next root: a
  // tangent hit (normal -x, facing the axis) or nothing before the exit, never NaN.
  Hit after = trace(b, {float(kR - kr), -5, 0}, {0, 1, 0}, 4.5f);
  REQUIRE(after.hit);
  REQUIRE(finite(after));
  bool touch = std::abs(after.t - 5) < 1e-6;
  REQUIRE((touch || closeT(after.t, 6)));
  if (touch) REQUIRE(angleBetween(Vec3d(after.s.ng), {-1, 0, 0}) < 1e-6);
  // (2) Vertically at x = R - r, y = 0: tangent from outside to the tube's cross-section
  // at (R - r, 0, 0). A double root: a hit at t = 3 with normal -x, or a miss.
  Hit v = trace(b, {float(kR - kr), 0, 3}, {0, 0, -1});
  if (v.hit) {
    REQUIRE(finite(v));
    REQUIRE(std::abs(v.t - 3) < 1e-6);
    REQUIRE(angleBetween(Vec3d(v.s.ng), {-1, 0, 0}) < 1e-6);
  }
  // (3) Tangent rays in every direction of the inner equator's tangent plane at random
  // points of the ring: no NaN, and a hit, if any, is the touch point or a true crossing.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(0, 1);
  for (int i = 0; i < 500; ++i) {
    double a = 2 * M_PI * uni(rng), tilt = M_PI * (uni(rng) - 0.5);
    Vec3d p((kR - kr) * std::cos(a), (kR - kr) * std::sin(a), 0);
    Vec3d tangent(-std::sin(a), std::cos(a), 0);
    Vec3d d = tangent * std::cos(tilt) + Vec3d(0, 0, std::sin(tilt));
    Hit t = trace(b, Vec3f(p - d * 3.0), Vec3f(d));
    if (!t.hit) continue;
    REQUIRE(finite(t));
    REQUIRE(std::abs(torusDistance(Vec3d(t.s.p))) < 1e-6);
  }
}

TEST_CASE("Torus.TangentToTheOuterEquator", "[algebraic]") {
  Built b = attach(R"({"type":"torus"})");
  // Along y at x = R + r: touches the outer equator at y = 0 (t = 5). A hit there with
  // normal +x, or a miss; never NaN.
  Hit h = trace(b, {float(kR + kr), -5, 0}, {0, 1, 0});
  if (h.hit) {
    REQUIRE(finite(h));
    REQUIRE(std::abs(h.t - 5) < 1e-6);
    REQUIRE(angleBetween(Vec3d(h.s.ng), {1, 0, 0}) < 1e-6);
  }
  // 1e-6 inside: two crossings at y = -+sqrt((R+r)^2 - (R+r-1e-6)^2) (3.2e-3 apart);
  // 1e-6 outside: none.
  double x = kR + kr - 1e-6, y = std::sqrt((kR + kr) * (kR + kr) - x * x);
  std::vector<Crossing> c = crossingsOf(b, {x, -5, 0}, {0, 1, 0});
  REQUIRE(c.size() == 2);
  REQUIRE(std::abs(c[0].t - (5 - y)) < 1e-9);
  REQUIRE(std::abs(c[1].t - (5 + y)) < 1e-9);
  REQUIRE(angleBetween(c[0].normal, torusNormal({x, -y, 0})) < 1e-9);
  REQUIRE(crossingsOf(b, {kR + kr + 1e-6, -5, 0}, {0, 1, 0}).empty());
  REQUIRE_FALSE(trace(b, {float(kR + kr + 1e-6), -5, 0}, {0, 1, 0}).hit);
  // Over the top circle (z = r) the same: a ray along x at z = r + 1e-9 misses.
  REQUIRE(crossingsOf(b, {-5, 0, kr + 1e-9}, {1, 0, 0}).empty());
}

TEST_CASE("Torus.GrazingRaysAt1e-6Radians", "[algebraic]") {
  Built b = attach(R"({"type":"torus"})");
  // The roots of a double ray, touches included, as intersect() sees them.
  const auto* surface = dynamic_cast<const SurfaceShape*>(b.shape.get());
  REQUIRE(surface);
  // A ray entering the outer, convex half of the tube (cos v > 0.2) at P under 1e-6 rad
  // from the tangent plane, from 1 unit away: the first root is P at t = 1. The chord
  // inside is about 2 rho 1e-6 long, rho the radius of normal curvature along the ray
  // (between r and (R + r cos v) / cos v <= 6.25 here), and dips rho 1e-12 / 2 below the
  // surface, so |p| peaks at ~1e-13 between its two roots for the most curved chords,
  // about the rounding bound of the quartic's evaluation. Resolved pairs give t = 1 to
  // 1e-8 (the root's conditioning is 1 / sin 1e-6); a pair below the bound is one tangent
  // touch at the chord's middle, within rho 1e-6 of P. Either way the hit is on the
  // surface to 1e-12; CSG (crossings) sees no chord for a touch.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(0, 1);
  double theta = 1e-6, worstResolved = 0, worstTouch = 0, worstDistance = 0;
  int resolved = 0, touches = 0;
  for (int i = 0; i < 1000; ++i) {
    double u = 2 * M_PI * uni(rng), v = std::acos(0.2 + 0.8 * uni(rng)) * (uni(rng) < 0.5 ? -1 : 1);
    Vec3d p = torusPoint(u, v), n = torusNormal(p);
    Vec3d s = normalize(cross(n, Vec3d(0.3, -0.5, 0.8))), t = cross(n, s);
    double a = 2 * M_PI * uni(rng);
    Vec3d tangent = s * std::cos(a) + t * std::sin(a);
    Vec3d d = tangent * std::cos(theta) - n * std::sin(theta);
    double first = -1;
    bool crossing = false;
    surface->worldRoots(p - d, d, 0.0, kInf, [&](double tt, bool c) {
      first = tt;
      crossing = c;
      return true;
    });
    REQUIRE(first > 0);
    worstDistance = std::max(worstDistance, std::abs(torusDistance(p - d + d * first)));
    if (crossing) {
      ++resolved;
      worstResolved = std::max(worstResolved, std::abs(first - 1));
      std::vector<Crossing> c = crossingsOf(b, p - d, d);
      REQUIRE(c.size() >= 2);
      REQUIRE(c[0].entering);
      REQUIRE(c[0].t == first);
      REQUIRE(c[1].t - c[0].t < 2 * 6.25 * theta * 1.01);  // the short chord
    } else {
      ++touches;
      worstTouch = std::max(worstTouch, std::abs(first - 1));
    }
    // The float path on the rounded ray: no NaN, and its hit lies on the torus.
    Hit h = trace(b, Vec3f(p - d), Vec3f(d));
    if (h.hit) {
      REQUIRE(finite(h));
      REQUIRE(std::abs(torusDistance(Vec3d(h.s.p))) < 1e-6);
    }
  }
  INFO("resolved " << resolved << " (worst |t - 1| " << worstResolved << "), touches " << touches
                   << " (worst " << worstTouch << "), worst distance " << worstDistance);
  REQUIRE(resolved >= 990);  // measured: 999 of 1000
  REQUIRE(worstResolved < 1e-8);
  REQUIRE(worstTouch <= 6.25 * theta);
  REQUIRE(worstDistance < 1e-12);
}

TEST_CASE("Torus.FarFromTheOrigin", "[algebraic]") {
  const Vec3d C(1e5, -3e4, 2e4);
  Built b = attach(translated("torus", C));
  // Axis rays, exact in float: hits at t = 3.75 and 4.25 exactly as near the origin.
  Hit h = trace(b, Vec3f(C + Vec3d(-5, 0, 0)), {1, 0, 0});
  REQUIRE(h.hit);
  REQUIRE(h.t == 3.75f);
  REQUIRE(h.s.p.x == float(C.x - 1.25));
  REQUIRE(angleBetween(Vec3d(h.s.ng), {-1, 0, 0}) < 1e-7);
  std::vector<Crossing> c = crossingsOf(b, C + Vec3d(-5, 0, 0), {1, 0, 0});
  REQUIRE(c.size() == 4);
  REQUIRE(std::abs(c[1].t - 4.25) < 1e-12);
  // Rays from near the torus and from the world origin at random points: the double
  // crossings lie on the surface to 1e-9 (solved relative to the torus's own origin),
  // and the Embree hit agrees with them to a float ulp of t, its float point within its
  // pError of the surface.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(0, 1);
  double worstSolid = 0, worstFloat = 0;
  for (int i = 0; i < 1000; ++i) {
    double u = 2 * M_PI * uni(rng), v = 2 * M_PI * uni(rng);  // drawn in order: not as arguments
    Vec3d target = C + torusPoint(u, v);
    Vec3d from = i % 2 ? C + Vec3d{uni(rng) - 0.5, uni(rng) - 0.5, 3} : Vec3d(0, 0, 0);
    Vec3f of = toFloat(from), df = toFloat(normalize(target - from));
    std::vector<Crossing> cs = crossingsOf(b, Vec3d(of), Vec3d(df));
    if (cs.empty()) continue;  // the rounded ray may pass just beside a silhouette
    for (const Crossing& x : cs)
      worstSolid = std::max(worstSolid, std::abs(torusDistance(Vec3d(of) + Vec3d(df) * x.t - C)));
    Hit hf = trace(b, of, df);
    REQUIRE(hf.hit);
    REQUIRE(finite(hf));
    REQUIRE(closeT(hf.t, cs[0].t));
    double dist = std::abs(torusDistance(Vec3d(hf.s.p) - C));
    REQUIRE(dist <= length(Vec3d(hf.s.pError)));
    worstFloat = std::max(worstFloat, dist);
  }
  INFO("worst distance from the torus: double crossings " << worstSolid << ", float hits " << worstFloat);
  REQUIRE(worstSolid < 1e-9);
  REQUIRE(worstFloat < 0.01);  // an ulp at 1e5 is 0.0078
}

namespace {

struct SpawnStats {
  int rays = 0, selfHits = 0, wrong = 0, refractedMisses = 0;
};

// From random hits on the torus, reflected and refracted (ior 1.5) rays leave the surface
// through offsetRayOrigin; each must find the torus where the double-precision Solid
// path says (not again at t ~ 0), and every refracted ray must find the exit.
SpawnStats spawnFrom(const Built& b, Vec3d centre, bool offset) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(0, 1);
  SpawnStats st;
  for (int i = 0; i < 1500; ++i) {
    double u = 2 * M_PI * uni(rng), v = 2 * M_PI * uni(rng);
    Vec3d p = torusPoint(u, v);
    Vec3d from = centre + p + torusNormal(p) * 0.1 + Vec3d{uni(rng), uni(rng), uni(rng)} * 0.02;
    Vec3f d(normalize(centre + p - from));
    Hit h = trace(b, Vec3f(from), d);
    if (!h.hit) continue;
    Vec3f wo = -d, wr = reflectDirection(wo, h.s.ng), wt;
    bool refracts = refractDirection(wo, h.s.ng, 1 / 1.5f, wt);
    for (int k = 0; k < 2; ++k) {
      if (k == 1 && !refracts) continue;
      Vec3f w = k == 0 ? wr : wt;
      Vec3f o = offset ? offsetRayOrigin(h.s.p, h.s.pError, h.s.ng, w) : h.s.p;
      ++st.rays;
      Hit again = trace(b, o, w);
      std::vector<Crossing> ref = crossingsOf(b, Vec3d(o), Vec3d(w));
      if (again.hit && again.t < 1e-3 * kr) ++st.selfHits;
      if (k == 1 && !again.hit) ++st.refractedMisses;
      if (again.hit && !ref.empty() && !closeT(again.t, ref[0].t)) ++st.wrong;
      if (again.hit) REQUIRE(finite(again));
    }
  }
  return st;
}

}  // namespace

TEST_CASE("Torus.SpawnedRaysDoNotReHitTheSurface", "[algebraic]") {
  for (Vec3d centre : {Vec3d(0, 0, 0), Vec3d(1e5, -3e4, 2e4)}) {
    Built b = attach(translated("torus", centre));
    SpawnStats s = spawnFrom(b, centre, true);
    INFO("centre " << centre.x << ": " << s.rays << " rays");
    REQUIRE(s.rays > 2000);
    REQUIRE(s.selfHits == 0);
    REQUIRE(s.refractedMisses == 0);
    REQUIRE(s.wrong == 0);
    if (centre.x > 0) {  // the control: without the offset, rays re-hit where they start
      SpawnStats raw = spawnFrom(b, centre, false);
      REQUIRE(raw.selfHits > 0);
    }
  }
}

namespace {

std::string termsJson(const std::vector<Term>& terms) {
  std::ostringstream s;
  s.precision(17);
  s << "[";
  for (size_t n = 0; n < terms.size(); ++n) {
    const Term& t = terms[n];
    s << (n ? "," : "") << "[" << t.a << "," << t.i << "," << t.j << "," << t.k << "]";
  }
  return s.str() + "]";
}

std::string algebraic(const std::vector<Term>& terms, double half, const std::string& extra = "") {
  std::ostringstream s;
  s.precision(17);
  s << "{\"type\":\"algebraic\",\"terms\":" << termsJson(terms) << ",\"bounds\":{\"min\":[" << -half << ","
    << -half << "," << -half << "],\"max\":[" << half << "," << half << "," << half << "]}" << extra << "}";
  return s.str();
}

// prod_k (x^2 + y^2 + z^2 - k^2) for k = 1..m: m concentric spheres, degree 2m, as terms.
std::vector<Term> concentricSpheres(int m) {
  std::vector<double> c{1};  // coefficients of the product in s = x^2 + y^2 + z^2
  for (int k = 1; k <= m; ++k) {
    std::vector<double> next(c.size() + 1, 0);
    for (size_t i = 0; i < c.size(); ++i) {
      next[i + 1] += c[i];
      next[i] -= double(k * k) * c[i];
    }
    c = next;
  }
  std::vector<Term> terms;
  auto fact = [](int n) {
    double f = 1;
    for (int i = 2; i <= n; ++i) f *= i;
    return f;
  };
  for (int e = 0; e < int(c.size()); ++e)  // s^e = sum e! / (a! b! g!) x^2a y^2b z^2g
    for (int a = 0; a <= e; ++a)
      for (int bb = 0; a + bb <= e; ++bb) {
        int g = e - a - bb;
        terms.push_back({c[e] * fact(e) / (fact(a) * fact(bb) * fact(g)), 2 * a, 2 * bb, 2 * g});
      }
  return terms;
}

}  // namespace

TEST_CASE("Algebraic.SphereAsTermsAgreesWithTheSphere", "[algebraic]") {
  const Vec3d c(0.3, -0.2, 0.1);
  std::vector<Term> sphere{{1, 2, 0, 0}, {1, 0, 2, 0}, {1, 0, 0, 2}, {-1, 0, 0, 0}};
  std::ostringstream ball;
  ball << "{\"type\":\"sphere\",\"center\":[" << c.x << "," << c.y << "," << c.z << "],\"radius\":1}";
  std::string alg = algebraic(sphere, 1.5, ",\"closed\":true,\"transform\":[{\"translate\":[0.3,-0.2,0.1]}]");
  Built a = attach(alg), s = attach(ball.str());
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> uni(-1, 1);
  int both = 0;
  for (int i = 0; i < 2000; ++i) {
    Vec3d o = c + Vec3d{uni(rng), uni(rng), uni(rng)} * 3.0;
    Vec3d d = normalize(c + Vec3d{uni(rng), uni(rng), uni(rng)} * 1.1 - o);
    Hit ha = trace(a, Vec3f(o), Vec3f(d)), hs = trace(s, Vec3f(o), Vec3f(d));
    REQUIRE(ha.hit == hs.hit);
    if (!ha.hit) continue;
    ++both;
    REQUIRE(closeT(ha.t, hs.t));
    REQUIRE(angleBetween(Vec3d(ha.s.ng), Vec3d(hs.s.ng)) < 1e-6);
    std::vector<Crossing> ca = crossingsOf(a, o, d), cs = crossingsOf(s, o, d);
    REQUIRE(ca.size() == cs.size());
    for (size_t k = 0; k < ca.size(); ++k) {
      REQUIRE(std::abs(ca[k].t - cs[k].t) < 1e-12);
      REQUIRE(ca[k].entering == cs[k].entering);
      REQUIRE(angleBetween(ca[k].normal, cs[k].normal) < 1e-12);
    }
  }
  REQUIRE(both > 300);
  // Its area by Crofton's formula, against 4 pi: within 2%.
  REQUIRE(std::abs(a.shape->area() / (4 * M_PI) - 1) < 0.02);
}

TEST_CASE("Algebraic.TorusAsTermsAgreesWithTheTorus", "[algebraic]") {
  // The coefficients first: the closed form of the torus and the term expansion are the
  // same polynomial in s, to rounding (1e-13 of the coefficients' magnitudes).
  std::vector<Term> terms = torusTerms(kR, kr);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> uni(-1, 1);
  for (int i = 0; i < 200; ++i) {
    Vec3d o = Vec3d{uni(rng), uni(rng), uni(rng)} * 2.0, d = normalize(Vec3d{uni(rng), uni(rng), uni(rng)});
    double c1[5], m1[5], c2[5], m2[5];
    torusQuartic(kR, kr, o, d, c1, m1);
    expandTerms(terms, 4, o, d, c2, m2);
    for (int k = 0; k <= 4; ++k) REQUIRE(std::abs(c1[k] - c2[k]) <= 1e-13 * m2[k]);
  }
  // Then the shapes, under a rotation and a translation.
  std::string place = ",\"transform\":[{\"rotate\":[1,2,3,40]},{\"translate\":[0.5,0,-1]}]";
  Built t = attach("{\"type\":\"torus\"" + place + "}");
  Built a = attach(algebraic(terms, 1.3, ",\"closed\":true" + place));
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    Vec3d o = Vec3d(0.5, 0, -1) + Vec3d{uni(rng), uni(rng), uni(rng)} * 3.0;
    Vec3d d = normalize(Vec3d(0.5, 0, -1) + Vec3d{uni(rng), uni(rng), uni(rng)} - o);
    std::vector<Crossing> ct = crossingsOf(t, o, d), ca = crossingsOf(a, o, d);
    REQUIRE(ct.size() == ca.size());
    for (size_t k = 0; k < ct.size(); ++k) {
      REQUIRE(std::abs(ct[k].t - ca[k].t) < 1e-10);
      REQUIRE(ct[k].entering == ca[k].entering);
      REQUIRE(angleBetween(ct[k].normal, ca[k].normal) < 1e-9);
    }
    Hit ht = trace(t, Vec3f(o), Vec3f(d)), ha = trace(a, Vec3f(o), Vec3f(d));
    REQUIRE(ht.hit == ha.hit);
    if (!ht.hit) continue;
    REQUIRE(closeT(ha.t, ht.t));
    ++hits;
  }
  REQUIRE(hits > 300);
}

TEST_CASE("Algebraic.DoubleKeepsRootsThatFloatLoses", "[algebraic]") {
  // The control. A thin torus (R = 1, r = 1e-3) seen along x from 10 units away: roots at
  // t = 8.999, 9.001, 10.999, 11.001, pairs 2e-3 apart. Between a pair |p(t)| peaks at
  // about r^2 (2R)^2 = 4e-6, while the coefficients are about 1e4 (|o|^4): float's rounding
  // (6e-8 x 1e4 = 6e-4) swamps the peak, double's (1.1e-16 x 1e4) does not. The same
  // code (ray_polynomial.h, polynomial.h) runs in both precisions.
  auto solve = [](auto zero) {
    using T = decltype(zero);
    T c[5], m[5];
    torusQuartic<T>(T(1), T(1e-3), Vec3<T>(T(-10), 0, 0), Vec3<T>(1, 0, 0), c, m);
    poly::Root<T> roots[poly::kMaxDegree];
    int n = poly::findRoots<T>(c, m, 4, T(0), T(20), roots);
    std::vector<std::pair<double, bool>> out;
    for (int i = 0; i < n; ++i) out.push_back({double(roots[i].t), roots[i].crossing});
    return out;
  };
  const double expected[4] = {8.999, 9.001, 10.999, 11.001};
  auto d = solve(0.0);
  REQUIRE(d.size() == 4);
  for (int k = 0; k < 4; ++k) {
    REQUIRE(std::abs(d[k].first - expected[k]) < 1e-8);
    REQUIRE(d[k].second);
  }
  auto f = solve(0.0f);
  int found = 0;
  for (auto [t, crossing] : f)
    for (double e : expected) found += crossing && std::abs(t - e) < 2e-4;
  INFO("float: " << f.size() << " roots, " << found << " of the 4 crossings within 2e-4");
  REQUIRE(found < 4);
  // The standard torus from 10 units already loses its crossings in float; double finds
  // them to 1e-10 (terms of 5e4 cancel to 0 at the root: the evaluation's rounding, ~1e-11,
  // over p'(8.75) = 2.5; the shape itself re-bases the ray near the torus and does better).
  double c[5], m[5];
  torusQuartic(1.0, 0.25, Vec3d(-10, 0, 0), Vec3d(1, 0, 0), c, m);
  poly::Root<double> roots[4];
  REQUIRE(poly::findRoots(c, m, 4, 0.0, 20.0, roots) == 4);
  REQUIRE(std::abs(roots[0].t - 8.75) < 1e-10);
}

TEST_CASE("Algebraic.DegreeEightConcentricSpheres", "[algebraic]") {
  // prod_{k=1..4} (|p|^2 - k^2): eight roots on every line through the centre, at
  // -4, -3, -2, -1, 1, 2, 3, 4 from it; nested shells alternate outside / inside.
  Built b = attach(algebraic(concentricSpheres(4), 4.5, ",\"closed\":true"));
  REQUIRE(b.shape->describe() == "algebraic (degree 8, 35 terms)");
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> uni(-1, 1);
  for (int i = 0; i < 200; ++i) {
    Vec3d d = normalize(Vec3d{uni(rng), uni(rng), uni(rng)});
    std::vector<Crossing> c = crossingsOf(b, -d * 6.0, d);
    REQUIRE(c.size() == 8);
    const double radius[8] = {4, 3, 2, 1, -1, -2, -3, -4};
    for (int k = 0; k < 8; ++k) {
      REQUIRE(std::abs(c[k].t - (6 - radius[k])) < 1e-10);
      REQUIRE(c[k].entering == (k % 2 == 0));
    }
  }
  Hit h = trace(b, {0, 0, 6}, {0, 0, -1}, 2.5f);  // from inside the outer shell
  REQUIRE(h.hit);
  REQUIRE(closeT(h.t, 3));  // r = 3
}

TEST_CASE("Algebraic.EveryDegreeAsProductsOfPlanes", "[algebraic]") {
  // prod_i (x - r_i) for the first n of eight offsets: n parallel planes, degree n = 1..8
  // (each degree takes its own path through the solver's levels). An oblique ray crosses
  // plane x = r at t = (r - o_x) / d_x, alternately entering and leaving.
  const double offsets[8] = {-0.9, 0.75, -0.4, 0.1, 0.55, -0.15, 0.3, -0.65};
  Vec3d o(-1.5, 0.2, -0.3), d = normalize(Vec3d(1, 0.3, 0.2));
  for (int n = 1; n <= 8; ++n) {
    std::vector<double> c{1};  // coefficients in x of the product
    for (int i = 0; i < n; ++i) {
      std::vector<double> next(c.size() + 1, 0);
      for (size_t k = 0; k < c.size(); ++k) {
        next[k + 1] += c[k];
        next[k] -= offsets[i] * c[k];
      }
      c = next;
    }
    std::vector<Term> terms;
    for (int k = 0; k <= n; ++k) terms.push_back({c[k], k, 0, 0});
    Built b = attach(algebraic(terms, 1, ",\"closed\":true"));
    std::vector<double> expected(offsets, offsets + n);
    std::sort(expected.begin(), expected.end());
    std::vector<Crossing> x = crossingsOf(b, o, d);
    INFO("degree " << n);
    REQUIRE(int(x.size()) == n);
    for (int k = 0; k < n; ++k) REQUIRE(std::abs(x[k].t - (expected[k] - o.x) / d.x) < 1e-10);
    Hit h = trace(b, Vec3f(o), Vec3f(d));
    REQUIRE(h.hit);
    REQUIRE(std::abs(h.s.p.x - expected[0]) < 1e-6);
    // grad F at the first plane: the sign of prod_{j > 0} (r_0 - r_j), (-1)^(n-1).
    REQUIRE(angleBetween(Vec3d(h.s.ng), {n % 2 ? 1.0 : -1.0, 0, 0}) < 1e-6);
    REQUIRE(x[0].entering == (n % 2 == 0));
  }
}

TEST_CASE("Algebraic.BadInput", "[algebraic]") {
  auto build = [](const std::string& s) { return test::build<Shape>(TypeCategory::Shape, Json::parse(s)); };
  const std::string box = ",\"bounds\":{\"min\":[-1,-1,-1],\"max\":[1,1,1]}";
  REQUIRE_THROWS_WITH(build("{\"type\":\"algebraic\",\"terms\":[[1,2,0,0],[1,0,2]]" + box + "}"),
                      "test: x.terms[1]: expected [a, i, j, k], got [1,0,2]");
  REQUIRE_THROWS_WITH(build("{\"type\":\"algebraic\",\"terms\":[[1,2,0,-1]]" + box + "}"),
                      "test: x.terms[0]: expected exponents i, j, k as integers from 0 to 8, got [1,2,0,-1]");
  REQUIRE_THROWS_WITH(
      build("{\"type\":\"algebraic\",\"terms\":[[1,1.5,0,0]]" + box + "}"),
      "test: x.terms[0]: expected exponents i, j, k as integers from 0 to 8, got [1,1.5,0,0]");
  REQUIRE_THROWS_WITH(build("{\"type\":\"algebraic\",\"terms\":[[1,4,4,1]]" + box + "}"),
                      "test: x.terms[0]: degree 9 exceeds the maximum 8, got [1,4,4,1]");
  REQUIRE_THROWS_WITH(build("{\"type\":\"algebraic\",\"terms\":[[1,1,0,0],[-1,1,0,0],[2,0,0,0]]" + box + "}"),
                      "test: x.terms: the polynomial is constant: no surface");
  REQUIRE_THROWS_WITH(build("{\"type\":\"algebraic\",\"terms\":[[1,1,0,0]]}"),
                      "test: x.bounds: missing required key");
  REQUIRE_THROWS_WITH(
      build("{\"type\":\"algebraic\",\"terms\":[[1,1,0,0]],\"bounds\":{\"min\":[0,0,0],\"max\":[1,0,1]}}"),
      "test: x.bounds: expected max > min on every axis");
  REQUIRE_THROWS_WITH(
      build("{\"type\":\"torus\",\"major_radius\":1,\"minor_radius\":1.5}"),
      "test: x.minor_radius: expected minor_radius < major_radius (a ring torus), got 1.5 >= 1");
  REQUIRE_THROWS_WITH(build("{\"type\":\"torus\",\"radius\":1}"), "test: x.radius: unknown key");
  // Not declared closed: no Solid view.
  REQUIRE(build("{\"type\":\"algebraic\",\"terms\":[[1,1,0,0]]" + box + "}")->solid() == nullptr);
}

TEST_CASE("Torus.AreaSamplingAndCsg", "[algebraic]") {
  Built b = attach(R"({"type":"torus","transform":[{"scale":2}]})");
  REQUIRE(std::abs(b.shape->area() - 4 * M_PI * M_PI * kR * kr * 4) < 1e-4);
  // Non-uniform scale: the integrated area against Crofton's estimate of the generic path.
  Built s = attach(R"({"type":"torus","transform":[{"scale":[1,2,0.5]}]})");
  Built alg = attach(algebraic(torusTerms(kR, kr), 1.3, ",\"transform\":[{\"scale\":[1,2,0.5]}]"));
  REQUIRE(std::abs(s.shape->area() / alg.shape->area() - 1) < 0.02);
  for (int i = 0; i < 200; ++i) {  // samples lie on the surface, normals outward
    SurfaceSample p = b.shape->sampleArea({(i + 0.5f) / 200, std::fmod(i * 0.618f, 1.0f)}, 0.5f);
    REQUIRE(std::abs(torusDistance(Vec3d(p.p) / 2.0)) < 1e-6);
    REQUIRE(angleBetween(Vec3d(p.n), torusNormal(Vec3d(p.p) / 2.0)) < 1e-5);
    SurfaceSample q = s.shape->sampleArea({(i + 0.5f) / 200, std::fmod(i * 0.618f, 1.0f)}, 0.5f);
    REQUIRE(std::abs(torusDistance(Vec3d(q.p) / Vec3d(1, 2, 0.5))) < 1e-6);
  }
  // The torus is a CSG operand: a torus minus a sphere at (R, 0, 0) is open there.
  Built d = attach(R"({"type":"csg","op":"difference","left":{"type":"torus"},
                       "right":{"type":"sphere","center":[1,0,0],"radius":0.4}})");
  Hit h = trace(d, {5, 0, 0}, {-1, 0, 0});  // the sphere cuts away x in [0.6, 1.4]: next is x = -0.75
  REQUIRE(h.hit);
  REQUIRE(closeT(h.t, 5 + 0.75));
  REQUIRE(angleBetween(Vec3d(h.s.ng), {1, 0, 0}) < 1e-6);
}
