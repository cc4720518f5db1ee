// Scene loading: typed parameters with unread-key errors, the registry, effects
// analysis and determinism, from small dicts.
#include <catch2/catch.hpp>

#include "core/effects/core_effects.h"
#include "core/error.h"
#include "core/render/renderer.h"
#include "test_helpers.h"

using namespace lancer;

TEST_CASE("Params.UnreadKeyIsAnError") {
  REQUIRE_THROWS_WITH(test::scene(R"({"objects":[{"type":"sphere","radius":1,"radus":2}]})"),
                      "test: objects[0].radus: unknown key");
  REQUIRE_THROWS_WITH(test::scene(R"({"film":{"width":10,"hieght":5}})"), "test: film.hieght: unknown key");
  REQUIRE_THROWS_WITH(test::scene(R"({"objetcs":[]})"), "test: objetcs: unknown key");
}

TEST_CASE("Params.TypedValues") {
  REQUIRE_THROWS_WITH(test::scene(R"({"objects":[{"type":"sphere","radius":-1}]})"),
                      "test: objects[0].radius: expected a positive number, got -1");
  REQUIRE_THROWS_WITH(test::scene(R"({"objects":[{"type":"sphere","radius":"big"}]})"),
                      "test: objects[0].radius: expected a positive number, got \"big\"");
  REQUIRE_THROWS_WITH(test::scene(R"({"background":[1,2]})"),
                      "test: background: expected a non-negative number or a triple of them, got [1,2]");
  REQUIRE_THROWS_WITH(test::scene(R"({"film":{"spp":0}})"), "test: film.spp: expected an integer >= 1, got 0");
  REQUIRE_THROWS_WITH(test::scene(R"({"lancer":2})"),
                      "test: lancer: the scene has format version 2, this lancer reads version 1");
}

TEST_CASE("Registry.UnknownTypeNamesTheKnownOnes") {
  // The list also names plugin types (loaded or not), so check the core's are there.
  using Catch::Contains;
  REQUIRE_THROWS_WITH(test::scene(R"({"objects":[{"type":"teapot"}]})"),
                      Catch::StartsWith("test: objects[0].type: unknown shape type 'teapot' (known: ") &&
                          Contains("box") && Contains("mesh") && Contains("quad") && Contains("sphere"));
  REQUIRE(Registry::global().has(TypeCategory::Integrator, "whitted"));
  REQUIRE(Registry::global().providerOf(TypeCategory::Shape, "sphere").empty());  // a core type
}

TEST_CASE("Registry.PluginLoadedOnFirstUse") {
  auto plain = test::scene(R"({"objects":[{"type":"sphere"}]})");
  REQUIRE(plain->plugins.empty());
  auto textured = test::scene(R"({"textures":{"c":{"type":"checker"}},
     "materials":{"m":{"type":"phong","kd":{"texture":"c"}}},"objects":[{"type":"sphere","material":"m"}]})");
  REQUIRE(textured->plugins.count("textures") == 1);
  REQUIRE(Registry::global().providerOf(TypeCategory::Texture, "checker") == "textures");
}

TEST_CASE("Material.EnergyCheck") {
  REQUIRE_THROWS_WITH(test::scene(R"({"materials":{"hot":{"type":"phong","kd":0.6,"ks":0.3,"kr":0.2}}})"),
                      Catch::StartsWith("test: materials.hot: kd + ks + kr + kt exceeds 1 in the red channel"));
}

TEST_CASE("Effects.OnlyWhatTheSceneCallsFor") {
  auto scene = test::scene(R"({
    "lights":[{"type":"point","position":[0,3,0],"intensity":1,"shadows":false},{"type":"ambient","intensity":0.1}],
    "materials":{"m":{"type":"phong","kd":0.5},"unused":{"type":"phong","kd":0,"kt":0.9}},
    "objects":[{"type":"sphere","material":"m"}]})");
  const Effects& e = scene->effects;
  REQUIRE_FALSE(e.runs("refraction"));  // the kt material is not used by any object
  REQUIRE_FALSE(e.runs("reflection"));
  REQUIRE_FALSE(scene->shadowRays[0]);
  REQUIRE(e.runs("ambient"));
  auto glass = test::scene(R"({"materials":{"g":{"type":"phong","kd":0,"kt":0.9}},"objects":[{"type":"sphere","material":"g"}]})");
  REQUIRE(glass->effects.runs("refraction"));
  REQUIRE(glass->effects.runs("reflection"));  // total internal reflection needs mirror rays
}

TEST_CASE("Render.DeterministicAcrossThreadCounts") {
  std::vector<std::string> small{"film.width=40", "film.height=30", "film.spp=3"};
  auto scene = loadSceneFile(LANCER_SOURCE_DIR "/scenes/whitted.json", small);
  RenderControl c1, c2, c3;
  ImageChannels one = render(*scene, {0, 1}, c1).film.resolve(3, scene->film.aovs);
  ImageChannels two = render(*scene, {0, 2}, c2).film.resolve(3, scene->film.aovs);
  REQUIRE(one.pixels == two.pixels);  // bit for bit
  small.push_back("film.seed=1");
  auto reseeded = loadSceneFile(LANCER_SOURCE_DIR "/scenes/whitted.json", small);
  ImageChannels other = render(*reseeded, {0, 2}, c3).film.resolve(3, scene->film.aovs);
  REQUIRE(other.pixels != one.pixels);
}

TEST_CASE("Effects.CoreIdsAreFixedAndMatchTheirNames") {
  const EffectId ids[] = {effects::kReflection, effects::kRefraction, effects::kTransparency,
                          effects::kTransparentShadows, effects::kAmbient, effects::kEmission,
                          effects::kBump, effects::kAlphaCutouts, effects::kRayDifferentials,
                          effects::kMedia, effects::kTextures};
  size_t i = 0;
  for (const char* name : effects::kCoreNames) {
    INFO(name);
    REQUIRE(effectId(name).index == ids[i].index);
    ++i;
  }
  REQUIRE(i == std::size(ids));
  // A name no one declared gets an id of its own, past the core's.
  REQUIRE(effectId("test_a_plugin_effect").index >= i);
  // The bit test and the name agree on a real analysis; the control effect does not run.
  auto scene = test::scene(R"({"materials":{"g":{"type":"phong","kd":0,"kt":0.9}},"objects":[{"type":"sphere","material":"g"}]})");
  REQUIRE(scene->effects.runs(effects::kRefraction));
  REQUIRE(scene->effects.runs("refraction"));
  REQUIRE_FALSE(scene->effects.runs(effects::kMedia));
  REQUIRE_FALSE(scene->effects.runs(effects::kAlphaCutouts));
}
