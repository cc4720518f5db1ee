// bezier_patch (plugin "patches"): Whitted's bounding spheres + Newton against surfaces
// known in closed form (a plane, the hyperbolic paraboloid z = x y), against the patch's
// own equation (a curved dome evaluated with plugins/patches/bezier.h, the same surface
// the plugin intersects), degenerate corners (collapsed edges, the teapot's lid knob and
// bottom), the accuracy knob, spawned rays, 1e5 units from the origin, patch-file errors.
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/math/float_error.h"
#include "core/render/renderer.h"
#include "plugins/patches/bezier.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

// Linear precision: control points at (i/3, j/3) of a bilinear map reproduce it exactly.
bezier::Patch bilinearPatch(Vec3d p00, Vec3d p10, Vec3d p01, Vec3d p11) {
  bezier::Patch p;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      double u = i / 3.0, v = j / 3.0;
      p[4 * j + i] = p00 * ((1 - u) * (1 - v)) + p10 * (u * (1 - v)) + p01 * ((1 - u) * v) + p11 * (u * v);
    }
  return p;
}

// A dome over a quarter disc: radius u along the cubic quarter-circle arc A(v), height
// 1 - u^2 (Bezier coefficients 1, 1, 2/3, 0). The edge u = 0 collapses to the apex (0,0,1),
// where dP/dv = 0 and the limit normal is +z. The region under it is convex.
bezier::Patch domePatch() {
  const double k = 0.5522847498;
  Vec3d arc[4] = {{1, 0, 0}, {1, k, 0}, {k, 1, 0}, {0, 1, 0}};
  double z[4] = {1, 1, 2.0 / 3.0, 0};
  bezier::Patch p;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) p[4 * j + i] = Vec3d(arc[j].x * i / 3.0, arc[j].y * i / 3.0, z[i]);
  return p;
}

Json patchJson(const bezier::Patch& p) {
  Json list = Json::array();
  for (const Vec3d& c : p) list.push_back({c.x, c.y, c.z});
  return list;
}

std::unique_ptr<RenderScene> patchScene(const std::vector<bezier::Patch>& patches,
                                        Json extra = Json::object()) {
  Json object = {{"type", "bezier_patch"}, {"patches", Json::array()}};
  for (const auto& p : patches) object["patches"].push_back(patchJson(p));
  for (auto& [k, v] : extra.items()) object[k] = v;
  Json scene = {{"objects", Json::array({object})}};
  return loadSceneJson(scene, "test", LANCER_SOURCE_DIR);
}

struct Traced {
  bool hit = false;
  RayHit rh;
  SurfaceHit s;
};

Traced trace(const Scene& scene, Vec3f o, Vec3f d, uint32_t mask = kCameraRayMask) {
  Traced out;
  Ray ray;
  ray.origin = o;
  ray.direction = d;
  ray.mask = mask;
  out.hit = scene.embree->intersect(ray, out.rh);
  if (out.hit) out.s = scene.objects[out.rh.geomId].shape->surfaceHit(ray, out.rh);
  return out;
}

bool finite(const SurfaceHit& s) {
  return isFinite(s.p) && isFinite(s.ng) && isFinite(s.ns) && isFinite(s.pError);
}

// The exact hit of the float ray on a patch, by Newton in double from a nearby guess.
bezier::NewtonResult exactHit(const bezier::Patch& p, Vec3f o, Vec3f d, double u, double v, double t) {
  return bezier::newton(p, Vec3d(o), Vec3d(d), u, v, t, 0, 1, 0, 1, 50, 1e-15, 1e-12);
}

double distanceToLine(Vec3d p, Vec3d o, Vec3d d) {
  Vec3d w = p - o;
  return length(w - d * (dot(w, d) / dot(d, d)));
}

}  // namespace

TEST_CASE("Patches.PlanarPatchExactHitsAndNormals", "[patches]") {
  // P(u, v) = (2u - 1, 2v - 1, 0.3): a flat, evenly spaced control grid.
  auto scene = patchScene({bilinearPatch({-1, -1, 0.3}, {1, -1, 0.3}, {-1, 1, 0.3}, {1, 1, 0.3})});
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> pos(-0.95f, 0.95f), tilt(-0.4f, 0.4f);
  for (int i = 0; i < 500; ++i) {
    Vec3f o{pos(rng), pos(rng), 3.0f}, d = normalize(Vec3f{tilt(rng), tilt(rng), -1});
    double t = (double(o.z) - 0.3) / -double(d.z);  // the plane, in double, for the float ray
    Vec3d x = Vec3d(o) + Vec3d(d) * t;
    if (std::abs(x.x) > 0.999 || std::abs(x.y) > 0.999) continue;
    Traced h = trace(*scene, o, d);
    REQUIRE(h.hit);
    REQUIRE(finite(h.s));
    REQUIRE(std::abs(h.rh.t - t) <= 2e-7 * t);            // float t: within an ulp or two
    REQUIRE(length(Vec3d(h.s.p) - x) <= 4e-7);            // the float point: within an ulp or two
    REQUIRE(length(h.s.ng - Vec3f(0, 0, 1)) <= 1e-7f);    // exact normal
    REQUIRE(std::abs(h.s.uv.x - (x.x + 1) / 2) <= 1e-6);  // (u, v) the patch parameters
    REQUIRE(std::abs(h.s.uv.y - (x.y + 1) / 2) <= 1e-6);
  }
  // Misses beside the patch, and a ray parallel to the plane (tangent) just above it.
  REQUIRE_FALSE(trace(*scene, {1.2f, 0, 3}, {0, 0, -1}).hit);
  REQUIRE_FALSE(trace(*scene, {-2, 0, 0.3f + 1e-6f}, {1, 0, 0}).hit);
  // Grazing at 1e-6 rad: the hit is where the float ray really meets the plane.
  Vec3f o{-0.9f, 0.1f, 0.3f + 1e-6f}, d = normalize(Vec3f(1, 0, -1e-6f));
  double t = (double(o.z) - 0.3) / -double(d.z);
  Traced g = trace(*scene, o, d);
  REQUIRE(g.hit);
  REQUIRE(std::abs(g.rh.t - t) <= 1e-6 * t);
  REQUIRE(length(g.s.ng - Vec3f(0, 0, 1)) <= 1e-7f);
  // A mirroring transform keeps the outward side: z -> -z maps the plane to z = -0.3 and its
  // +z side to -z, although dP/du x dP/dv of the mirrored control points is still +z.
  Json mirror = {{"transform", Json::array({{{"scale", {1, 1, -1}}}})}};
  auto mirrored = patchScene({bilinearPatch({-1, -1, 0.3}, {1, -1, 0.3}, {-1, 1, 0.3}, {1, 1, 0.3})}, mirror);
  Traced m = trace(*mirrored, {0.1f, 0.2f, -3}, {0, 0, 1});
  REQUIRE(m.hit);
  REQUIRE(std::abs(m.s.p.z + 0.3f) <= 1e-7f);
  REQUIRE(length(m.s.ng - Vec3f(0, 0, -1)) <= 1e-7f);
}

TEST_CASE("Patches.HyperbolicParaboloidAnalytic", "[patches]") {
  // P(u, v) = (u, v, u v) exactly: the surface z = x y over the unit square, normal
  // (-y, -x, 1) / sqrt(1 + x^2 + y^2). The ray meets it where (ox + t dx)(oy + t dy) = oz + t dz.
  auto scene = patchScene({bilinearPatch({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 1})});
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> pos(0.02, 0.98), dir(-1, 1);
  int tested = 0;
  for (int i = 0; i < 400; ++i) {
    Vec3d target{pos(rng), pos(rng), 0};
    target.z = target.x * target.y;
    Vec3d from = target + normalize(Vec3d{dir(rng), dir(rng), 1.5}) * 2.0;
    Vec3f o(from), d(normalize(target - from));
    double a = double(d.x) * d.y, b = double(o.x) * d.y + double(o.y) * d.x - d.z,
           c = double(o.x) * o.y - o.z;
    double disc = b * b - 4 * a * c;
    REQUIRE(disc >= 0);
    double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
    double r0 = q / a, r1 = c / q, t = 1e30;
    for (double r : {r0, r1}) {
      Vec3d x = Vec3d(o) + Vec3d(d) * r;
      if (r > 0 && r < t && x.x >= 0 && x.x <= 1 && x.y >= 0 && x.y <= 1) t = r;
    }
    Vec3d x = Vec3d(o) + Vec3d(d) * t;
    if (std::min({x.x, x.y, 1 - x.x, 1 - x.y}) < 1e-3) continue;  // not along the border
    Traced h = trace(*scene, o, d);
    REQUIRE(h.hit);
    REQUIRE(finite(h.s));
    REQUIRE(std::abs(h.rh.t - t) <= 3e-7 * t);
    REQUIRE(length(Vec3d(h.s.p) - x) <= 5e-7);
    Vec3d n = normalize(Vec3d(-x.y, -x.x, 1));
    REQUIRE(length(Vec3d(h.s.ng) - n) <= 2e-6);
    REQUIRE(std::abs(h.s.uv.x - x.x) <= 1e-6);
    REQUIRE(std::abs(h.s.uv.y - x.y) <= 1e-6);
    ++tested;
  }
  REQUIRE(tested > 350);
}

TEST_CASE("Patches.CurvedPatchSatisfiesItsEquation", "[patches]") {
  // A dome, and the same dome bent by random control-point offsets: the hit point must be
  // P(u, v) at the reported (u, v) and lie on the ray, and the normal be dP/du x dP/dv there.
  bezier::Patch dome = domePatch(), bent = dome;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.15, 0.15), pos(-2, 2);
  for (Vec3d& c : bent) c += Vec3d{jitter(rng), jitter(rng), jitter(rng)};
  for (const bezier::Patch& patch : {dome, bent}) {
    auto scene = patchScene({patch});
    int hits = 0;
    for (int i = 0; i < 2000; ++i) {
      Vec3f o{float(pos(rng)), float(pos(rng)), 3}, d = normalize(Vec3f(0.5f, 0.5f, 0.2f) - o);
      d = normalize(d + Vec3f{float(jitter(rng)), float(jitter(rng)), 0});
      Traced h = trace(*scene, o, d);
      if (!h.hit) continue;
      ++hits;
      REQUIRE(finite(h.s));
      Vec3d onPatch = bezier::point(patch, h.s.uv.x, h.s.uv.y);
      // float (u, v) moves the point by |dP/du| 6e-8; the float point is off by 1 ulp
      REQUIRE(length(onPatch - Vec3d(h.s.p)) <= 1e-6);
      REQUIRE(distanceToLine(Vec3d(h.s.p), Vec3d(o), Vec3d(d)) <= 1e-6);
      Vec3d n = bezier::normal(patch, h.s.uv.x, h.s.uv.y, 1.0);
      REQUIRE(length(Vec3d(h.s.ng) - n) <= 1e-5);
      REQUIRE(h.s.ns == h.s.ng);
      // the nearest hit: the exact root from the ray's start is not closer
      bezier::NewtonResult r = exactHit(patch, o, d, h.s.uv.x, h.s.uv.y, h.rh.t);
      REQUIRE(r.converged);
      REQUIRE(std::abs(r.t - h.rh.t) <= 1e-6 * r.t);
    }
    REQUIRE(hits > 200);
  }
}

TEST_CASE("Patches.DegenerateCorners", "[patches]") {
  // The dome's edge u = 0 collapses to the apex: rays at and around it.
  auto scene = patchScene({domePatch()});
  for (float s : {0.f, 1e-7f, 1e-5f, 1e-3f, 0.02f}) {
    Traced h = trace(*scene, {s, s, 3}, {0, 0, -1});
    REQUIRE(h.hit);
    REQUIRE(finite(h.s));
    REQUIRE(std::abs(length(h.s.ng) - 1) <= 1e-6f);
    // z = 1 - r^2 (up to the arc's 3e-4 radial error): normal (2x, 2y, 1) / |.|
    Vec3d n = normalize(Vec3d(2.0 * s, 2.0 * s, 1));
    REQUIRE(length(Vec3d(h.s.ng) - n) <= 2e-3);
    REQUIRE(std::abs(h.s.p.z - (1 - 2.0 * s * s)) <= 2e-3 * s + 1e-6);
  }
  // Grazing over the apex, and from below through it: finite or a clean miss.
  for (Vec3f d : {Vec3f(1, 1, -1e-6f), Vec3f(1, 0.3f, -1e-3f), Vec3f(0, 0, 1)}) {
    Vec3f o = Vec3f(0, 0, 1) - normalize(d) * 2.0f;
    Traced h = trace(*scene, o, normalize(d));
    if (h.hit) REQUIRE(finite(h.s));
  }
  // The teapot: its lid knob top (0, 0, 3.15) and its bottom (0, 0, 0) are corners where
  // four patches each collapse an edge. Straight down and straight up through them.
  auto teapot = test::scene(R"({"objects":[{"type":"bezier_patch","file":"scenes/data/teapot.patches"}]})");
  for (float e : {0.f, 1e-6f, 1e-3f}) {
    Traced top = trace(*teapot, {e, -e, 5}, {0, 0, -1});
    INFO("e " << e);
    REQUIRE(top.hit);
    REQUIRE(finite(top.s));
    REQUIRE(std::abs(top.s.p.z - 3.15f) <= 1e-4f);
    REQUIRE(top.s.ng.z >= 0.9999f);  // the knob's top is flat there
    Traced bottom = trace(*teapot, {e, e, -5}, {0, 0, 1});
    REQUIRE(bottom.hit);
    REQUIRE(finite(bottom.s));
    REQUIRE(std::abs(bottom.s.p.z) <= 1e-4f);
    REQUIRE(std::abs(bottom.s.ng.z) >= 0.9999f);
  }
  // No NaN anywhere on the teapot: rays from every side towards its middle.
  std::mt19937 rng(4);
  std::normal_distribution<float> g(0, 1);
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    Vec3f from = normalize(Vec3f{g(rng), g(rng), g(rng)}) * 8.0f;
    Vec3f to{g(rng), g(rng), 1.5f + g(rng)};
    Traced h = trace(*teapot, from, normalize(to - from));
    if (!h.hit) continue;
    ++hits;
    REQUIRE(finite(h.s));
    REQUIRE(std::abs(length(h.s.ng) - 1) <= 1e-5f);
  }
  REQUIRE(hits > 1000);
}

TEST_CASE("Patches.OccludedAgreesWithIntersect", "[patches]") {
  // Shadow rays stop at the first root they accept: they must agree with the closest hit
  // about whether anything lies in (0, tMax), for segments ending before, at and after it.
  auto teapot = test::scene(R"({"objects":[{"type":"bezier_patch","file":"scenes/data/teapot.patches"}]})");
  std::mt19937 rng(8);
  std::normal_distribution<float> g(0, 1);
  int occludedCount = 0;
  for (int i = 0; i < 2000; ++i) {
    Vec3f from = normalize(Vec3f{g(rng), g(rng), g(rng)}) * 7.0f, to{g(rng), g(rng), 1.5f + g(rng)};
    Ray ray;
    ray.origin = from;
    ray.direction = normalize(to - from);
    ray.mask = kShadowRayMask;
    RayHit rh;
    bool hit = teapot->embree->intersect(ray, rh);
    for (float tMax : {3.0f, 6.0f, 9.0f}) {
      ray.tMax = tMax;
      bool occluded = teapot->embree->occluded(ray);
      REQUIRE(occluded == (hit && rh.t < tMax));
      occludedCount += occluded;
    }
    ray.tMax = std::numeric_limits<float>::infinity();
  }
  REQUIRE(occludedCount > 500);
}

TEST_CASE("Patches.AccuracyKnob", "[patches]") {
  // Without Newton the hit is the leaf sphere's estimate: its error (distance to the exact
  // hit of the same ray) is bounded by the leaf radius and shrinks with it. With Newton it
  // is at float rounding whatever the subdivision.
  bezier::Patch dome = domePatch();
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> pos(0.1f, 0.6f);
  std::vector<std::pair<Vec3f, Vec3f>> rays;
  for (int i = 0; i < 300; ++i)
    rays.push_back({{pos(rng), pos(rng), 3}, normalize(Vec3f(0.05f, -0.03f, -1))});
  auto meanError = [&](double radius, bool newton) {
    auto scene = patchScene({dome}, {{"max_sphere_radius", radius}, {"newton", newton}});
    double sum = 0;
    int n = 0;
    for (auto& [o, d] : rays) {
      Traced h = trace(*scene, o, d);
      REQUIRE(h.hit);
      REQUIRE(finite(h.s));
      bezier::NewtonResult r = exactHit(dome, o, d, h.s.uv.x, h.s.uv.y, h.rh.t);
      REQUIRE(r.converged);
      sum += length(Vec3d(h.s.p) - bezier::point(dome, r.u, r.v));
      ++n;
    }
    return sum / n;
  };
  double previous = 1e9;
  for (double radius : {0.4, 0.1, 0.025, 0.00625}) {
    double e = meanError(radius, false);
    INFO("max_sphere_radius " << radius << ": mean error " << e);
    REQUIRE(e < 0.7 * previous);  // each halving of the depth's radius... at least 30% better
    REQUIRE(e <= radius * 1.0);   // bounded by the leaf radius (dome radius ~1)
    previous = e;
    REQUIRE(meanError(radius, true) <= 2e-7);
  }
}

TEST_CASE("Patches.SpawnedRaysNoSelfHits", "[patches]") {
  // From hits on the dome (seen from above, the outside of a convex region), a ray leaving
  // outwards must miss and one going under the dome must not re-hit near its start; near
  // the origin and 1e5 units away. Control: without the offset, rays do re-hit.
  for (Vec3d shift : {Vec3d(0, 0, 0), Vec3d(1e5, -3e4, 2e4)}) {
    Json move = {{"transform", Json::array({{{"translate", {shift.x, shift.y, shift.z}}}})}};
    auto scene = patchScene({domePatch()}, move);
    std::mt19937 rng(6);
    std::uniform_real_distribution<float> pos(0.05f, 0.65f), ang(0, 6.2831853f);
    int selfHits = 0, rawSelfHits = 0, hits = 0;
    float maxOffset = 0;
    for (int i = 0; i < 1500; ++i) {
      Vec3f o = Vec3f(shift) + Vec3f{pos(rng), pos(rng), 4}, d = normalize(Vec3f(0.1f, 0.05f, -1));
      Traced h = trace(*scene, o, d);
      if (!h.hit) continue;
      ++hits;
      Vec3f n = h.s.ng, s, t;
      orthonormalBasis(n, s, t);
      float a = ang(rng);
      Vec3f tangent = s * std::cos(a) + t * std::sin(a);
      Vec3f outward = normalize(n * 0.3f + tangent), inward = normalize(-n * 0.5f + tangent);
      for (int k = 0; k < 2; ++k) {
        Vec3f w = k == 0 ? outward : inward;
        Vec3f start = offsetRayOrigin(h.s.p, h.s.pError, h.s.ng, w);
        maxOffset = std::max(maxOffset, length(start - h.s.p));
        Traced again = trace(*scene, start, w, kSecondaryRayMask);
        if (again.hit) REQUIRE(finite(again.s));
        if (again.hit && (k == 0 || again.rh.t < 1e-3f)) ++selfHits;
        Traced raw = trace(*scene, h.s.p, w, kSecondaryRayMask);
        if (raw.hit && (k == 0 || raw.rh.t < 1e-3f)) ++rawSelfHits;
      }
    }
    INFO("shift " << shift.x << ": hits " << hits << ", self-hits " << selfHits << ", without offset "
                  << rawSelfHits << ", max offset " << maxOffset);
    REQUIRE(hits > 700);
    REQUIRE(selfHits == 0);
    REQUIRE(rawSelfHits > 0);
    // a few ulps of the hit's magnitude (an ulp at 1e5 is 0.0078)
    float ulp = std::max(1.0f, float(length(shift))) * 1.2e-7f;
    REQUIRE(maxOffset < 16 * ulp);
  }
}

TEST_CASE("Patches.FarFromOrigin", "[patches]") {
  // The hyperbolic paraboloid placed 1e5 units away: hits agree with the analytic surface
  // to the float spacing there (an ulp at 1e5 is 0.0078).
  Vec3d shift{1e5, -3e4, 2e4};
  Json move = {{"transform", Json::array({{{"translate", {shift.x, shift.y, shift.z}}}})}};
  auto scene = patchScene({bilinearPatch({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 1})}, move);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(0.05, 0.95);
  for (int i = 0; i < 300; ++i) {
    Vec3d target{pos(rng), pos(rng), 0};
    target.z = target.x * target.y;
    Vec3f o(shift + target + Vec3d(0.3, -0.2, 2)), d(normalize(shift + target - Vec3d(o)));
    Traced h = trace(*scene, o, d);
    REQUIRE(h.hit);
    REQUIRE(finite(h.s));
    Vec3d local = Vec3d(h.s.p) - shift;
    REQUIRE(std::abs(local.z - local.x * local.y) <= 0.02);  // on the surface, to the float grid
    REQUIRE(distanceToLine(Vec3d(h.s.p), Vec3d(o), Vec3d(d)) <= 0.02);
    REQUIRE(length(Vec3d(h.s.ng) - normalize(Vec3d(-h.s.uv.y, -h.s.uv.x, 1))) <= 1e-5);
    // the parameters are those of the exact hit of the float ray, computed in double
    Vec3d lo = Vec3d(o) - shift;
    REQUIRE(std::abs(h.s.uv.x - (lo.x + double(d.x) * h.rh.t)) <= 1e-3);
  }
}

TEST_CASE("Patches.InlineAndFileErrors", "[patches]") {
  namespace fs = std::filesystem;
  fs::path dir = fs::temp_directory_path() / "lancer_test_patches";
  fs::create_directories(dir);
  auto load = [&](const std::string& text) {
    fs::path file = dir / "bad.patches";
    std::ofstream(file) << text;
    Json scene = {{"objects", Json::array({{{"type", "bezier_patch"}, {"file", file.string()}}})}};
    loadSceneJson(scene, "test", LANCER_SOURCE_DIR);
  };
  // Errors inside the file name the scene and the key first.
  std::string f = "test: objects[0].file: " + (dir / "bad.patches").string();
  std::string indices = "1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16\n";
  std::string vertices = "16\n";
  for (int i = 0; i < 16; ++i) vertices += std::to_string(i % 4) + ".0," + std::to_string(i / 4) + ",0\n";
  REQUIRE_NOTHROW(load("1\n" + indices + vertices));
  REQUIRE_THROWS_WITH(load("one\n" + indices + vertices),
                      f + ":1: expected a patch count (one positive integer), got 'one'");
  REQUIRE_THROWS_WITH(load("0\n" + vertices),
                      f + ":1: expected a patch count (one positive integer), got '0'");
  REQUIRE_THROWS_WITH(load("2\n" + indices + vertices),
                      f + ":3: patch 2 of 2: expected 16 comma-separated vertex indices, got 1");
  REQUIRE_THROWS_WITH(load("1\n1,2,3,4,5,6,7,8,9,10,11,12,13,14,15\n" + vertices),
                      f + ":2: patch 1 of 1: expected 16 comma-separated vertex indices, got 15");
  REQUIRE_THROWS_WITH(load("1\n1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,x\n" + vertices),
                      f + ":2: patch 1 of 1: expected a positive integer vertex index, got 'x'");
  REQUIRE_THROWS_WITH(load("1\n1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,17\n" + vertices),
                      f + ":2: patch 1 of 1: vertex index 17 is out of range (16 vertices)");
  REQUIRE_THROWS_WITH(load("1\n1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,0\n" + vertices),
                      f + ":2: patch 1 of 1: expected a positive integer vertex index, got '0'");
  std::string missing = vertices;
  missing.replace(missing.find("1.0,0,0"), 7, "1.0,0");
  REQUIRE_THROWS_WITH(load("1\n" + indices + missing),
                      f + ":5: vertex 2 of 16: expected 3 comma-separated coordinates x,y,z, got 2");
  std::string word = vertices;
  word.replace(word.find("1.0,0,0"), 7, "1.0,zero,0");
  REQUIRE_THROWS_WITH(load("1\n" + indices + word),
                      f + ":5: vertex 2 of 16: expected a finite number, got 'zero'");
  REQUIRE_THROWS_WITH(load("1\n" + indices + "16\n0,0,0\n"),
                      f + ":5: unexpected end of file: expected vertex 2 of 16 (x,y,z)");
  REQUIRE_THROWS_WITH(load("1\n" + indices), f + ":3: unexpected end of file: expected a vertex count");
  REQUIRE_THROWS_WITH(load("1\n" + indices + vertices + "1,2,3\n"),
                      f + ":20: unexpected content after the last vertex");
  // Blank lines and '#' comments are skipped (line numbers still count them).
  REQUIRE_THROWS_WITH(load("# a comment\n\n1\n" + indices + "16\n0,0\n"),
                      f + ":6: vertex 1 of 16: expected 3 comma-separated coordinates x,y,z, got 2");
  fs::remove_all(dir);

  // Inline patches.
  REQUIRE_THROWS_WITH(
      test::scene(R"({"objects":[{"type":"bezier_patch","patches":[[[0,0,0]]]}]})"),
      "test: objects[0].patches[0]: expected a list of 16 control points [x, y, z], got [[0,0,0]]");
  Json bad = patchJson(domePatch());
  bad[5] = {1, 2};
  Json scene = {{"objects", Json::array({{{"type", "bezier_patch"}, {"patches", Json::array({bad})}}})}};
  REQUIRE_THROWS_WITH(
      loadSceneJson(scene, "test", LANCER_SOURCE_DIR),
      "test: objects[0].patches[0][5]: expected a point [x, y, z] of finite numbers, got [1,2]");
  REQUIRE_THROWS_WITH(test::scene(R"({"objects":[{"type":"bezier_patch"}]})"),
                      "test: objects[0]: give the control points as 'patches' or a patch 'file'");
  REQUIRE_THROWS_WITH(
      test::scene(
          R"({"objects":[{"type":"bezier_patch","file":"scenes/data/teapot.patches","max_depth":11}]})"),
      "test: objects[0].max_depth: expected at most 10 (4^depth spheres per patch), got 11");
  REQUIRE_THROWS_WITH(
      test::scene(
          R"({"objects":[{"type":"bezier_patch","file":"scenes/data/teapot.patches","max_sphere_radius":1e-9,"max_depth":10}]})"),
      "test: objects[0].max_sphere_radius: the bounding-sphere tree would exceed 4194304 spheres: "
      "raise max_sphere_radius or lower max_depth");
  bezier::Patch flat;
  for (Vec3d& c : flat) c = {1, 2, 3};
  REQUIRE_THROWS_WITH(patchScene({flat}),
                      "test: objects[0].patches: patch 1 is degenerate (all 16 control points coincide)");
}

TEST_CASE("Patches.TeapotFileLoads", "[patches]") {
  auto teapot = test::scene(R"({"objects":[{"type":"bezier_patch","file":"scenes/data/teapot.patches"}]})");
  const std::string what = teapot->objects[0].shape->describe();
  REQUIRE_THAT(what, Catch::Contains("32 patches"));
  // The body's widest circle is x^2 + y^2 = 2^2 at z = 0.9, a row of patch corners; the
  // ray along x = 0 also runs along the seam between two patches. The normal points out.
  Traced side = trace(*teapot, {0, -6, 0.9f}, {0, 1, 0});
  REQUIRE(side.hit);
  REQUIRE(std::abs(side.s.p.y + 2.0f) <= 1e-5f);
  REQUIRE(length(side.s.ng - Vec3f(0, -1, 0)) <= 1e-4f);
  REQUIRE(teapot->objects[0].shape->area() > 20);
}
