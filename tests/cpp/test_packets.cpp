// Camera rays in packets (Accelerator::intersectPacket, rtcIntersect16): the same hits as one
// ray at a time, on triangles, user geometry (core spheres, quadrics) and instances, coherent
// or not, with partial and invalid lanes. (Curves: every scene of scenes/, hair included,
// renders bit for bit as before, tests/python/test_bit_identical.py.)
#include <catch2/catch.hpp>

#include "core/geometry/accelerator.h"
#include "core/sampling/sample_stream.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

const char* kMixedScene = R"({
  "film": {"width": 8, "height": 8, "spp": 1},
  "camera": {"type": "perspective", "position": [0, 1, 6], "look_at": [0, 0, 0], "fov": 50},
  "materials": {"m": {"type": "diffuse", "reflectance": 0.5}},
  "prototypes": {"p": [{"type": "sphere", "radius": 0.4, "material": "m"},
                       {"type": "quad", "corner": [-0.5, -0.5, 0.6], "edge_u": [1, 0, 0], "edge_v": [0, 1, 0],
                        "material": "m"}]},
  "objects": [
    {"type": "quad", "corner": [-4, -1, 4], "edge_u": [8, 0, 0], "edge_v": [0, 0, -8], "material": "m"},
    {"type": "sphere", "center": [-1.2, 0, 0], "radius": 0.8, "material": "m"},
    {"type": "quadric", "kind": "cylinder", "a": 0.3, "b": 0.3, "bounds": {"min": [-0.3, -0.3, 0], "max": [0.3, 0.3, 1.5]},
     "capped": true, "material": "m", "transform": [{"rotate": [1, 0, 0, -90]}, {"translate": [1.4, -1, 0]}]},
    {"type": "instance", "prototype": "p", "transform": [{"rotate": [0, 1, 0, 30]}, {"translate": [0.3, 0.2, 1]}]},
    {"type": "instance", "prototype": "p", "transform": [{"translate": [-0.4, 1.2, -1]}]}
  ]})";

bool sameHit(bool foundA, const RayHit& a, bool foundB, const RayHit& b) {
  if (foundA != foundB) return false;
  if (!foundA) return true;
  return a.t == b.t && a.geomId == b.geomId && a.primId == b.primId && a.instId == b.instId && a.u == b.u &&
         a.v == b.v && a.ng.x == b.ng.x && a.ng.y == b.ng.y && a.ng.z == b.ng.z;
}

}  // namespace

TEST_CASE("Packets.SameHitsAsSingleRays") {
  auto scene = test::scene(kMixedScene);
  const Accelerator& accel = *scene->accelerator;
  SampleStream random(11, 0, 0);
  int hitsSeen = 0, instanceHits = 0, userHits = 0, compared = 0;
  for (int round = 0; round < 400; ++round) {
    const bool coherent = round % 2 == 0;
    const int count = 1 + round % 16;
    Ray rays[16];
    for (int k = 0; k < count; ++k) {
      Vec2f u = random.next2D();
      if (coherent) {  // a 4 x 4 block of camera rays somewhere on the film
        int bx = round % 7, by = (round / 7) % 7;
        rays[k] = scene->camera->generateRay({bx + (k % 4 + u.x) * 0.25f, by + (k / 4 + u.y) * 0.25f},
                                             {0.5f, 0.5f});
      } else {  // scattered origins and directions
        Vec2f v = random.next2D();
        rays[k].origin = Vec3f(4 * u.x - 2, 3 * u.y - 0.9f, 4 * v.x - 2);
        float phi = 2 * kPi * v.y, z = 2 * random.next1D() - 1, r = std::sqrt(std::max(0.0f, 1 - z * z));
        rays[k].direction = Vec3f(r * std::cos(phi), z, r * std::sin(phi));
        rays[k].tMin = 1e-4f;
        rays[k].mask = kSecondaryRayMask;
      }
    }
    if (round % 5 == 0) rays[count / 2].direction = Vec3f(0.f);  // an invalid lane: not traced
    RayHit packetHits[16], single;
    bool packetFound[16];
    accel.intersectPacket(rays, count, packetHits, packetFound);
    for (int k = 0; k < count; ++k) {
      bool found = isValidRay(rays[k]) && accel.intersect(rays[k], single);
      INFO("round " << round << ", lane " << k);
      REQUIRE(sameHit(packetFound[k], packetHits[k], found, single));
      ++compared;
      if (found) {
        ++hitsSeen;
        if (single.instId != RayHit::kNoInstance) ++instanceHits;
        if (single.geomId == 1 || single.geomId == 2) ++userHits;
      }
    }
  }
  // Every kind was reached (the comparisons are not all misses).
  REQUIRE(hitsSeen > compared / 3);
  REQUIRE(instanceHits > 50);
  REQUIRE(userHits > 50);
}

TEST_CASE("Packets.DefaultTracesOneByOne") {
  // An accelerator that does not override intersectPacket traces each valid ray alone.
  struct Counting final : Accelerator {
    mutable int calls = 0;
    bool intersect(const Ray& ray, RayHit& hit) const override {
      ++calls;
      hit.t = ray.tMax;
      hit.geomId = 7;
      return ray.origin.x > 0;
    }
    bool occluded(const Ray&) const override { return false; }
    std::string describe() const override { return "counting"; }
  } accel;
  Ray rays[3];
  for (Ray& r : rays) r.direction = Vec3f(0, 0, -1);
  rays[0].origin.x = 1;
  rays[1].direction = Vec3f(0.f);  // invalid
  rays[2].origin.x = -1;
  RayHit hits[3];
  bool found[3];
  accel.intersectPacket(rays, 3, hits, found);
  REQUIRE(accel.calls == 2);
  REQUIRE(found[0]);
  REQUIRE_FALSE(found[1]);
  REQUIRE_FALSE(found[2]);
  REQUIRE(hits[0].geomId == 7);
}
