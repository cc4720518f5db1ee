// Keyframed animation (core/loader/animation.h): values at a frame, and its errors.
#include <catch2/catch.hpp>

#include "core/error.h"
#include "core/loader/animation.h"
#include "core/loader/scene_loader.h"
#include "core/render/renderer.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

Json animatedAt(const char* text, int frame) {
  Json json = Json::parse(text);
  json["frame"] = frame;
  applyAnimation(json, "anim.json");
  return json;
}

const char* kCameraPath = R"({
  "camera": {"position": [0, 1, 4]},
  "film": {"spp": 4},
  "objects": [{"type": "sphere", "radius": 1, "transform": [{"rotate": [0, 1, 0, 0]}]}],
  "animation": {"frames": [0, 40],
                "keys": {"camera.position": [[10, [0, 1, 4]], [30, [2, 1, 3]]],
                         "objects[0].transform": [[0, [{"rotate": [0, 1, 0, 0]}]], [40, [{"rotate": [0, 1, 0, 90]}]]],
                         "film.spp": [[0, 4], [40, 8]],
                         "objects[0].material": [[0, "red"], [20, "blue"]]}}})";

}  // namespace

TEST_CASE("Animation.InterpolatesBetweenKeys", "[animation]") {
  // Halfway between the camera's keys (frame 20 of 10..30): the midpoint, exactly.
  Json j = animatedAt(kCameraPath, 20);
  CHECK(j["camera"]["position"] == Json::parse("[1.0, 1, 3.5]"));
  // A rotation about the same axis turns at a constant rate: 90 * 20 / 40 degrees.
  CHECK(j["objects"][0]["transform"][0]["rotate"][3].get<double>() == 45.0);
  // Integers stay integers where they land on one (film.spp reads it), a fraction elsewhere.
  CHECK(j["film"]["spp"].is_number_integer());
  CHECK(j["film"]["spp"] == 6);
  CHECK(animatedAt(kCameraPath, 5)["film"]["spp"].get<double>() == 4.5);
  // A string cannot be interpolated: it holds the key at or before the frame.
  CHECK(j["objects"][0]["material"] == "blue");
  CHECK(animatedAt(kCameraPath, 19)["objects"][0]["material"] == "red");
}

TEST_CASE("Animation.IntegersAreExact", "[animation]") {
  // 0 -> 55 over 11 frames: 5 a frame. In floating point, 0 + 55 * (3 / 11) is
  // 14.999999999999998, a fraction an integer key would refuse.
  const char* text = R"({"film": {}, "animation": {"keys": {"film.spp": [[0, 0], [11, 55]]}}})";
  for (int f = 0; f <= 11; ++f) {
    Json j = animatedAt(text, f);
    CHECK(j["film"]["spp"].is_number_integer());
    CHECK(j["film"]["spp"] == 5 * f);
  }
  // Floats are exact at the keys themselves.
  const char* floats = R"({"camera": {}, "animation": {"keys": {"camera.fov": [[0, 0.1], [7, 0.7]]}}})";
  CHECK(animatedAt(floats, 7)["camera"]["fov"].get<double>() == 0.7);
  CHECK(animatedAt(floats, 0)["camera"]["fov"].get<double>() == 0.1);
}

TEST_CASE("Animation.HoldsOutsideTheKeys", "[animation]") {
  CHECK(animatedAt(kCameraPath, 0)["camera"]["position"] == Json::parse("[0, 1, 4]"));
  CHECK(animatedAt(kCameraPath, 10)["camera"]["position"] == Json::parse("[0, 1, 4]"));
  CHECK(animatedAt(kCameraPath, 30)["camera"]["position"] == Json::parse("[2, 1, 3]"));
  CHECK(animatedAt(kCameraPath, 1000)["camera"]["position"] == Json::parse("[2, 1, 3]"));
  CHECK(animationFrames(Json::parse(kCameraPath), "anim.json").last == 40);
  CHECK(animationFrames(Json::parse(R"({"frame": 7})"), "x").first == 7);
}

TEST_CASE("Animation.DifferentShapesHold", "[animation]") {
  // A transform of one step and one of two have different shapes: the earlier key holds.
  const char* text = R"({"objects": [{"transform": []}], "animation": {"keys": {"objects[0].transform":
      [[0, [{"scale": 1}]], [10, [{"scale": 2}, {"translate": [1, 0, 0]}]]]}}})";
  CHECK(animatedAt(text, 9)["objects"][0]["transform"] == Json::parse(R"([{"scale": 1}])"));
  CHECK(animatedAt(text, 10)["objects"][0]["transform"].size() == 2);
}

TEST_CASE("Animation.Errors", "[animation]") {
  auto message = [](const char* text) {
    Json json = Json::parse(text);
    try {
      applyAnimation(json, "anim.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  CHECK(message(R"({"animation": {"keys": {"camera.fov": [[4, 30], [2, 40]]}}})") ==
        "anim.json: animation.keys[\"camera.fov\"][1][0]: keyframes must be in strictly increasing frame "
        "order (2 follows 4)");
  CHECK(message(R"({"animation": {"keys": {"camera.fov": [[-1, 30]]}}})") ==
        "anim.json: animation.keys[\"camera.fov\"][0][0]: expected a frame, a non-negative integer, got -1");
  CHECK(message(R"({"animation": {"keys": {"camera.fov": 30}}})") ==
        "anim.json: animation.keys[\"camera.fov\"]: expected a non-empty list of [frame, value] keyframes, "
        "got 30");
  CHECK(message(R"({"objects": [], "animation": {"keys": {"objects[2].radius": [[0, 1]]}}})") ==
        "anim.json: animation.keys[\"objects[2].radius\"]: objects[2] is not an existing list entry");
  CHECK(message(R"({"animation": {"frames": [5, 2]}})") ==
        "anim.json: animation.frames: expected [first, last], non-negative integers with first <= last, got "
        "[5,2]");
  CHECK(message(R"({"animation": {"fps": 24}})") ==
        "anim.json: animation.fps: unknown key (animation takes \"frames\" and \"keys\")");
  CHECK(message(R"({"animation": {"keys": {"frame": [[0, 1]]}}})") ==
        "anim.json: animation.keys[\"frame\"]: the frame and the animation cannot be animated");
  // The control: a well-formed section passes.
  CHECK(message(R"({"camera": {}, "animation": {"keys": {"camera.fov": [[0, 30], [4, 40]]}}})") ==
        "(no error)");
}

TEST_CASE("Animation.FrameOfALoadedScene", "[animation]") {
  // The loader applies the animation at the frame --set picks: the film width is keyed
  // 16 -> 32 over frames 0..4, so frame 2 builds a 24-pixel film.
  Json scene = Json::parse(R"({"film": {"width": 16, "height": 8},
      "objects": [{"type": "sphere", "radius": 1}],
      "animation": {"frames": [0, 4], "keys": {"film.width": [[0, 16], [4, 32]]}}})");
  auto built = loadSceneJson(scene, "anim.json", LANCER_SOURCE_DIR, {"frame=2"});
  CHECK(built->film.width == 24);
  CHECK(built->frame == 2);
  CHECK(loadSceneJson(scene, "anim.json", LANCER_SOURCE_DIR)->film.width == 16);
  // An interpolated value an integer key cannot take names that key.
  scene["animation"]["keys"]["film.width"] = Json::parse("[[0, 16], [3, 32]]");
  // The error names the key where the value landed, and the animation key that set it.
  REQUIRE_THROWS_WITH(loadSceneJson(scene, "anim.json", LANCER_SOURCE_DIR, {"frame=1"}),
                      Catch::StartsWith("anim.json: film.width: ") && Catch::Contains("21.3") &&
                          Catch::EndsWith(" (animated: animation.keys[\"film.width\"] at frame 1)"));
  // The control: an error at a key the animation did not set says nothing of it.
  scene["film"]["height"] = -1;
  REQUIRE_THROWS_WITH(loadSceneJson(scene, "anim.json", LANCER_SOURCE_DIR, {"frame=0"}),
                      Catch::StartsWith("anim.json: film.height: ") && !Catch::Contains("animated"));
}
