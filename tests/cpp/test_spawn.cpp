// Spawned rays: offset by the hit's floating-point error bound, they never re-hit the
// surface they leave, even far from the origin, and the offset stays a few ulps.
#include <catch2/catch.hpp>
#include <random>

#include "core/math/float_error.h"
#include "core/render/renderer.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

struct SpawnStats {
  int selfHits = 0, misses = 0, wrongDistance = 0;
  float maxOffset = 0;
};

// Rays from outside aimed at random points of a sphere; from each hit, one ray leaves
// outwards (it must miss: the sphere is convex and alone) and one goes inside (it must
// reach the far side at the chord's length, not re-hit at t ~ 0).
SpawnStats sphereSpawns(const Scene& sceneRef, Vec3d centre, double radius, bool offset) {
  const Scene* scene = &sceneRef;
  // The far hit's distance is known to the float spacing at the sphere's position.
  double tolerance = std::max(1e-3 * radius, 8 * length(centre) * std::pow(2.0, -23));
  std::mt19937 rng(42);
  std::normal_distribution<double> g(0, 1);
  SpawnStats stats;
  for (int i = 0; i < 4000; ++i) {
    Vec3d n = normalize(Vec3d{g(rng), g(rng), g(rng)});
    Vec3d target = centre + n * radius;
    Vec3d from = centre + n * (radius * 3) + Vec3d{g(rng), g(rng), g(rng)} * 0.5;
    Ray ray;
    ray.origin = Vec3f(from);
    ray.direction = Vec3f(normalize(target - from));
    ray.mask = kCameraRayMask;
    RayHit rh;
    if (!scene->embree->intersect(ray, rh)) {
      ++stats.misses;
      continue;
    }
    SurfaceHit hit = scene->objects[rh.geomId].shape->surfaceHit(ray, rh);
    Vec3f nf = hit.ng;
    Vec3f s, t;
    orthonormalBasis(nf, s, t);
    double a = std::uniform_real_distribution<double>(0, 2 * M_PI)(rng);
    Vec3f tangent = s * float(std::cos(a)) + t * float(std::sin(a));
    Vec3f outward = normalize(nf * 0.3f + tangent);
    Vec3f inward = normalize(-nf * 0.5f + tangent);
    for (int k = 0; k < 2; ++k) {
      Vec3f d = k == 0 ? outward : inward;
      Ray spawned;
      spawned.origin = offset ? offsetRayOrigin(hit.p, hit.pError, hit.ng, d) : hit.p;
      spawned.direction = d;
      spawned.mask = kSecondaryRayMask;
      stats.maxOffset = std::max(stats.maxOffset, length(spawned.origin - hit.p));
      RayHit again;
      bool hitAgain = scene->embree->intersect(spawned, again);
      double chord = -2 * radius * dot(Vec3d(d), Vec3d(hit.ng));
      if (k == 0 && hitAgain) ++stats.selfHits;
      if (k == 1 && (!hitAgain || again.t < 1e-3 * radius)) ++stats.selfHits;
      if (k == 1 && hitAgain && std::abs(again.t - chord) > tolerance) ++stats.wrongDistance;
    }
  }
  return stats;
}

}  // namespace

TEST_CASE("Sphere.SpawnedRaysFarFromOrigin") {
  auto scene = test::scene(R"({"objects":[{"type":"sphere","center":[1e5,-3e4,2e4],"radius":1}]})");
  SpawnStats offset = sphereSpawns(*scene, {1e5, -3e4, 2e4}, 1, true);
  REQUIRE(offset.misses == 0);
  REQUIRE(offset.selfHits == 0);
  REQUIRE(offset.wrongDistance == 0);
  // The cure is bounded: a few ulps of the hit's magnitude (an ulp at 1e5 is 0.0078).
  REQUIRE(offset.maxOffset < 16 * 0.0078f);
  // The control: without the offset, rays leaving the surface do hit it again.
  SpawnStats raw = sphereSpawns(*scene, {1e5, -3e4, 2e4}, 1, false);
  REQUIRE(raw.selfHits > 0);
}

TEST_CASE("Sphere.SpawnedRaysNearOrigin") {
  auto scene = test::scene(R"({"objects":[{"type":"sphere","center":[0.5,0,0],"radius":2}]})");
  SpawnStats s = sphereSpawns(*scene, {0.5, 0, 0}, 2, true);
  REQUIRE(s.misses == 0);
  REQUIRE(s.selfHits == 0);
  REQUIRE(s.wrongDistance == 0);
}

TEST_CASE("Quad.NoShadowAcneFarFromOrigin") {
  // A plane 1e4 units from the origin, lit by a point light and by a directional light
  // at 2 degrees above the horizon: every shadow ray from the plane must reach the light.
  auto scene = test::scene(
      R"({"objects":[{"type":"quad","corner":[9900,10000,9900],"edge_u":[0,0,200],"edge_v":[200,0,0]}]})");
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(9910, 10090);
  Vec3f grazing = normalize(Vec3f(1, std::tan(radians(2)), 0.3f));
  int occludedWithOffset = 0, occludedWithout = 0, hits = 0;
  for (int i = 0; i < 20000; ++i) {
    Ray ray;
    ray.origin = {u(rng), 10050, u(rng)};
    ray.direction = normalize(Vec3f(0.1f, -1, 0.05f));
    RayHit rh;
    if (!scene->embree->intersect(ray, rh)) continue;
    ++hits;
    SurfaceHit hit = scene->objects[rh.geomId].shape->surfaceHit(ray, rh);
    for (const Vec3f& toLight : {normalize(Vec3f(10000, 10040, 10000) - hit.p), grazing}) {
      Ray shadow;
      shadow.direction = toLight;
      shadow.mask = kShadowRayMask;
      shadow.origin = offsetRayOrigin(hit.p, hit.pError, hit.ng, toLight);
      occludedWithOffset += scene->embree->occluded(shadow);
      shadow.origin = hit.p;
      occludedWithout += scene->embree->occluded(shadow);
    }
  }
  REQUIRE(hits == 20000);
  REQUIRE(occludedWithOffset == 0);
  REQUIRE(occludedWithout > 0);  // the control: acne without the offset
}

TEST_CASE("Quad.ContactShadowOfABoxOnAPlane") {
  // A box resting on a plane: points on the plane just outside the box's foot are lit
  // (no light leaks, no acne), points under it are in shadow. Light straight above.
  auto scene = test::scene(R"({
    "film":{"width":64,"height":64,"spp":1,"jitter":false},
    "camera":{"type":"orthographic","position":[0,5,0],"look_at":[0,0,0],"up":[0,0,-1],"height":2},
    "lights":[{"type":"directional","direction":[0,-1,0],"intensity":3.14159265}],
    "materials":{"white":{"type":"phong","kd":1}},
    "objects":[
      {"type":"quad","corner":[-1,0,1],"edge_u":[2,0,0],"edge_v":[0,0,-2],"material":"white"},
      {"type":"box","min":[-0.5,0,-0.5],"max":[0.5,0.5,0.5],"material":"white","visible_to_camera":false}]})");
  RenderControl control;
  RenderResult r = render(*scene, {1, 2}, control);
  ImageChannels img = r.film.resolve(1, {});
  int wrong = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      float px = -1 + (x + 0.5f) / 32, pz = -1 + (y + 0.5f) / 32;
      bool under = std::abs(px) < 0.5f && std::abs(pz) < 0.5f;
      float v = img.pixels[(size_t(y) * 64 + x) * 4];
      float expected = under ? 0.0f : 1.0f;  // kd / pi * E with E = pi
      if (std::abs(v - expected) > 1e-5f) ++wrong;
    }
  REQUIRE(wrong == 0);
  REQUIRE(r.rays.nonFinite == 0);
}
