// Ray differentials: the footprint of a pixel where the camera's neighbouring rays meet
// a surface, and how mirrors and refraction carry it on.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "core/integrators/shading.h"
#include "core/math/optics.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

constexpr int kSize = 100;
const float kPixelAtUnitDistance = 2 * std::tan(float(M_PI) * 40 / 360) / kSize;  // fov 40

std::string sceneWith(const std::string& objects) {
  return R"({"lancer": 1,
    "camera": {"type": "perspective", "position": [0,0,0], "look_at": [0,0,-1], "fov": 40},
    "film": {"width": 100, "height": 100, "spp": 1},
    "materials": {"mirror": {"type": "phong", "kd": 0, "kr": 1},
                  "glass": {"type": "phong", "kd": 0, "kt": 1, "ior": 1.5}},
    "objects": [)" +
         objects + "]}";
}

std::string quadAt(float z, float facing, const char* material = nullptr, float size = 40) {
  // A square of side `size` centred on the axis at z, facing +z (facing 1) or -z (-1).
  std::string corner =
      "[" + std::to_string(-size / 2) + "," + std::to_string(-size / 2) + "," + std::to_string(z) + "]";
  std::string eu = facing > 0 ? "[" + std::to_string(size) + ",0,0]" : "[0," + std::to_string(size) + ",0]";
  std::string ev = facing > 0 ? "[0," + std::to_string(size) + ",0]" : "[" + std::to_string(size) + ",0,0]";
  std::string m = material ? std::string(",\"material\": \"") + material + "\"" : "";
  return R"({"type": "quad", "corner": )" + corner + R"(, "edge_u": )" + eu + R"(, "edge_v": )" + ev + m +
         "}";
}

struct Traced {
  ShadedHit shaded;
  RayDifferential differential;
  Ray ray;
};

// The centre pixel's camera ray and its differential, traced to the first hit.
Traced cameraHit(Scene& scene) {
  scene.effects.set("ray_differentials", true);
  Vec2f film{kSize / 2 + 0.5f, kSize / 2 + 0.5f};
  Traced t;
  t.ray = scene.camera->generateRay(film, {0.5f, 0.5f});
  t.differential = scene.camera->generateDifferential(film, {0.5f, 0.5f}, t.ray, 1.0f);
  RayHit rh;
  REQUIRE(scene.accelerator->intersect(t.ray, rh));
  t.shaded = shadeHit(scene, t.ray, t.differential, rh);
  return t;
}

// The next hit along wi from a traced hit, with the given differential.
ShadedHit nextHit(const Scene& scene, const Traced& from, const Vec3f& wi, const RayDifferential& d) {
  Ray r;
  r.origin = from.shaded.hit.p + wi * 1e-3f;
  r.direction = wi;
  r.mask = kSecondaryRayMask;
  RayHit rh;
  REQUIRE(scene.accelerator->intersect(r, rh));
  return shadeHit(scene, r, d, rh);
}

}  // namespace

TEST_CASE("RayDifferential.FootprintGrowsLinearlyWithDistance") {
  for (float z : {1.0f, 2.0f, 4.0f, 8.0f, 64.0f}) {
    auto scene = test::scene(sceneWith(quadAt(-z, 1)).c_str());
    Traced t = cameraHit(*scene);
    const TextureQuery& q = t.shaded.sc.texture;
    float expected = z * kPixelAtUnitDistance;
    INFO("z " << z);
    CHECK(length(q.dpdx) == Approx(expected).epsilon(1e-3));
    CHECK(length(q.dpdy) == Approx(expected).epsilon(1e-3));
    CHECK(std::abs(dot(q.dpdx, q.dpdy)) <= 1e-3f * expected * expected);  // perpendicular, up to rounding
    // In (u,v) of a quad of side 40: the same length over 40.
    CHECK(std::abs(q.dudx) == Approx(expected / 40).epsilon(1e-3));
    CHECK(std::abs(q.dvdy) == Approx(expected / 40).epsilon(1e-3));
    CHECK(std::abs(q.dvdx) < 1e-6f);
  }
}

TEST_CASE("RayDifferential.ObliqueSurfaceStretchesTheFootprint") {
  // A plane tilted 60 degrees about x through (0,0,-4): the footprint is where the
  // neighbouring pixels' own rays meet it (computed here in double), about k / cos 60
  // long in y.
  auto scene = test::scene(sceneWith(R"({"type": "quad", "corner": [-20,-20,0], "edge_u": [40,0,0],
      "edge_v": [0,40,0], "transform": [{"rotate": [1,0,0,-60]}, {"translate": [0,0,-4]}]})")
                               .c_str());
  Traced t = cameraHit(*scene);
  const TextureQuery& q = t.shaded.sc.texture;
  Vec3d n(std::sin(-M_PI / 3) * 0, std::sin(M_PI / 3), std::cos(M_PI / 3));  // rotate (0,0,1) by -60 about x
  auto meet = [&](Vec2f film) {
    Ray r = scene->camera->generateRay(film, {0.5f, 0.5f});
    Vec3d o(r.origin), d(r.direction);
    double tHit = dot(Vec3d(0, 0, -4) - o, n) / dot(d, n);
    return o + d * tHit;
  };
  Vec3d centre = meet({50.5f, 50.5f});
  Vec3d expectedX = meet({51.5f, 50.5f}) - centre, expectedY = meet({50.5f, 51.5f}) - centre;
  CHECK(length(q.dpdx) == Approx(length(expectedX)).epsilon(1e-4));
  CHECK(length(q.dpdy) == Approx(length(expectedY)).epsilon(1e-4));
  CHECK(length(q.dpdy) == Approx(4 * kPixelAtUnitDistance / std::cos(float(M_PI) / 3)).epsilon(3e-2));
}

TEST_CASE("RayDifferential.FlatMirrorActsAsTheUnfoldedPath") {
  // Mirror at z = -2, receiver behind the camera at z = +3: 2 + 5 = 7 units of travel.
  auto scene = test::scene(sceneWith(quadAt(-2, 1, "mirror") + "," + quadAt(3, -1)).c_str());
  Traced t = cameraHit(*scene);
  Vec3f wi = reflectDirection(t.shaded.sc.wo, t.shaded.sc.n);
  RayDifferential reflected = reflectDifferential(t.shaded, t.differential, wi);
  REQUIRE(reflected.valid);
  ShadedHit receiver = nextHit(*scene, t, wi, reflected);
  CHECK(receiver.hit.p.z == Approx(3.0f));
  CHECK(length(receiver.sc.texture.dpdx) == Approx(7 * kPixelAtUnitDistance).epsilon(2e-3));
  CHECK(length(receiver.sc.texture.dpdy) == Approx(7 * kPixelAtUnitDistance).epsilon(2e-3));
}

TEST_CASE("RayDifferential.ConvexMirrorSpreadsTheFootprint") {
  // A sphere mirror of radius 1 whose front is at z = -2: dn/dx makes the reflected
  // rays diverge by the mirror's curvature (paraxial: footprint k (d1 + d2 (1 + 2 d1 / R)),
  // with d1 = 2 to the mirror and d2 = 5 back to the receiver at z = 3).
  auto scene =
      test::scene(sceneWith(R"({"type": "sphere", "center": [0,0,-3], "radius": 1, "material": "mirror"},)" +
                            quadAt(3, -1))
                      .c_str());
  Traced t = cameraHit(*scene);
  Vec3f wi = reflectDirection(t.shaded.sc.wo, t.shaded.sc.n);
  RayDifferential reflected = reflectDifferential(t.shaded, t.differential, wi);
  REQUIRE(reflected.valid);
  ShadedHit receiver = nextHit(*scene, t, wi, reflected);
  float expected = kPixelAtUnitDistance * (2 + 5 * (1 + 2 * 2 / 1.0f));
  CHECK(length(receiver.sc.texture.dpdx) == Approx(expected).epsilon(2e-2));
  // Control: the flat mirror's footprint is several times smaller.
  CHECK(length(receiver.sc.texture.dpdx) > 3 * 7 * kPixelAtUnitDistance);
}

TEST_CASE("RayDifferential.RefractionNarrowsTheSpreadByTheIndex") {
  // Into glass (ior 1.5) at z = -2, receiver inside at z = -5: the angle between the
  // neighbouring rays shrinks by 1 / 1.5, so the footprint is k (2 + 3 / 1.5).
  auto scene = test::scene(sceneWith(quadAt(-2, 1, "glass") + "," + quadAt(-5, 1)).c_str());
  Traced t = cameraHit(*scene);
  float eta = 1 / 1.5f;
  Vec3f wt;
  REQUIRE(refractDirection(t.shaded.sc.wo, t.shaded.sc.n, eta, wt));
  RayDifferential refracted = refractDifferential(t.shaded, t.differential, wt, eta);
  REQUIRE(refracted.valid);
  ShadedHit receiver = nextHit(*scene, t, wt, refracted);
  float expected = kPixelAtUnitDistance * (2 + 3 / 1.5f);
  CHECK(length(receiver.sc.texture.dpdx) == Approx(expected).epsilon(2e-3));
  // Control: without the index the footprint would be k (2 + 3).
  CHECK(length(receiver.sc.texture.dpdx) < 0.9f * 5 * kPixelAtUnitDistance);
}

TEST_CASE("RayDifferential.ScaleShrinksTheFootprintWithTheSampleCount") {
  auto scene = test::scene(sceneWith(quadAt(-4, 1)).c_str());
  scene->effects.set("ray_differentials", true);
  Vec2f film{50.5f, 50.5f};
  Ray ray = scene->camera->generateRay(film, {0.5f, 0.5f});
  RayHit rh;
  REQUIRE(scene->accelerator->intersect(ray, rh));
  ShadedHit full =
      shadeHit(*scene, ray, scene->camera->generateDifferential(film, {0.5f, 0.5f}, ray, 1.0f), rh);
  ShadedHit quarter =
      shadeHit(*scene, ray, scene->camera->generateDifferential(film, {0.5f, 0.5f}, ray, 0.25f), rh);
  CHECK(length(quarter.sc.texture.dpdx) == Approx(0.25f * length(full.sc.texture.dpdx)).epsilon(1e-3));
  // Without differentials the footprint stays zero: point lookups.
  ShadedHit none = shadeHit(*scene, ray, RayDifferential(), rh);
  CHECK_FALSE(none.sc.texture.hasFootprint());
}
