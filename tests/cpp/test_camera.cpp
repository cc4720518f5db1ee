// Cameras: the pixel-to-ray maps of the perspective (pinhole and thin lens) and
// orthographic cameras.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/camera/camera.h"
#include "test_helpers.h"

using namespace lancer;

TEST_CASE("Camera.PerspectiveCentreAndFov") {
  auto cam = test::build<Camera>(TypeCategory::Camera,
                                 test::json(R"({"type":"perspective","position":[1,2,3],"look_at":[1,2,-7],"fov":60})"));
  cam->setResolution(200, 100);
  Ray centre = cam->generateRay({100, 50}, {0.5f, 0.5f});
  REQUIRE(length(centre.direction - Vec3f(0, 0, -1)) < 1e-6f);
  REQUIRE(centre.origin == Vec3f(1, 2, 3));
  // fov spans the smaller dimension (height 100): the top edge is 30 degrees up.
  Ray top = cam->generateRay({100, 0}, {0.5f, 0.5f});
  REQUIRE(std::acos(dot(top.direction, Vec3f(0, 0, -1))) * 180 / M_PI == Approx(30).epsilon(1e-5));
  REQUIRE(top.direction.y > 0);
  // Image right is direction x up = +x here.
  Ray right = cam->generateRay({200, 50}, {0.5f, 0.5f});
  REQUIRE(right.direction.x > 0);
  REQUIRE(std::atan2(right.direction.x, -right.direction.z) * 180 / M_PI ==
          Approx(std::atan(2 * std::tan(M_PI / 6)) * 180 / M_PI).epsilon(1e-5));
  REQUIRE(cam->depth(Vec3f(5, 0, -7)) == Approx(10));
  REQUIRE_FALSE(cam->hasLens());
}

TEST_CASE("Camera.ThinLensFocuses") {
  auto cam = test::build<Camera>(
      TypeCategory::Camera,
      test::json(R"({"type":"perspective","position":[0,0,0],"look_at":[0,0,-1],"fov":40,"aperture":0.2,"focus_distance":5})"));
  cam->setResolution(64, 64);
  REQUIRE(cam->hasLens());
  // Rays through different lens points for the same pixel meet on the focal plane z = -5.
  Vec2f pixel{10.5f, 40.5f};
  Vec3f meet[3];
  Vec2f lens[3] = {{0.1f, 0.2f}, {0.9f, 0.5f}, {0.4f, 0.95f}};
  for (int i = 0; i < 3; ++i) {
    Ray r = cam->generateRay(pixel, lens[i]);
    float t = (-5 - r.origin.z) / r.direction.z;
    meet[i] = r.origin + r.direction * t;
  }
  REQUIRE(length(meet[0] - meet[1]) < 1e-5f);
  REQUIRE(length(meet[0] - meet[2]) < 1e-5f);
  Ray a = cam->generateRay(pixel, lens[0]), b = cam->generateRay(pixel, lens[1]);
  REQUIRE(length(a.origin - b.origin) > 0.01f);  // the lens has an extent
  REQUIRE(length(a.origin) <= 0.2f + 1e-6f);
}

TEST_CASE("Camera.OrthographicHeight") {
  auto cam = test::build<Camera>(
      TypeCategory::Camera, test::json(R"({"type":"orthographic","position":[0,5,0],"look_at":[0,0,0],"up":[0,0,-1],"height":4})"));
  cam->setResolution(100, 50);
  Ray top = cam->generateRay({50, 0}, {0.5f, 0.5f});
  Ray bottom = cam->generateRay({50, 50}, {0.5f, 0.5f});
  REQUIRE(top.direction == Vec3f(0, -1, 0));
  REQUIRE(length(top.origin - bottom.origin) == Approx(4));
  Ray left = cam->generateRay({0, 25}, {0.5f, 0.5f}), right = cam->generateRay({100, 25}, {0.5f, 0.5f});
  REQUIRE(length(left.origin - right.origin) == Approx(8));  // width follows the aspect ratio
}

TEST_CASE("Camera.RejectsDegenerateFrames") {
  REQUIRE_THROWS_WITH(test::build<Camera>(TypeCategory::Camera,
                                          test::json(R"({"type":"perspective","position":[0,0,0],"look_at":[0,1,0]})")),
                      "test: x.up: up is parallel to the view direction");
  REQUIRE_THROWS_WITH(test::build<Camera>(TypeCategory::Camera, test::json(R"({"type":"perspective","fov":190})")),
                      "test: x.fov: expected a field of view below 180 degrees, got 190");
}
