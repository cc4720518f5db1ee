// The aov integrator takes a shorter path on texture-free scenes (the shading frame and
// each object's albedo, no shading context): it must write what the shading path gives.
#include <catch2/catch.hpp>
#include <cstring>
#include <string>

#include "core/effects/core_effects.h"
#include "core/integrators/integrator.h"
#include "core/integrators/shading.h"
#include "core/integrators/visibility.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

bool sameBits(const Vec3f& a, const Vec3f& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
bool sameBits(float a, float b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace

TEST_CASE("Aov.TextureFreeScenesMatchTheShadingPath") {
  // Phong-shaded meshes (teapot), flat-shaded meshes and an emitter (cornell), spheres and
  // a quad (whitted, its checker replaced by a colour); with the camera moved into the
  // glass ball, every hit is on a back face.
  struct Case {
    const char* file;
    std::vector<std::string> overrides;
  };
  const char* plainFloor = "materials.floor.kd=0.5";
  for (const Case& c : {Case{"teapot", {}}, Case{"cornell", {}}, Case{"whitted", {plainFloor}},
                        Case{"whitted", {plainFloor, "camera.position=[0.45,0.9,1.4]"}}}) {
    std::vector<std::string> overrides = c.overrides;
    for (const char* o : {"integrator.type=aov", "film.width=48", "film.height=36"}) overrides.push_back(o);
    auto scene = loadSceneFile(LANCER_SOURCE_DIR "/scenes/" + std::string(c.file) + ".json", overrides);
    REQUIRE_FALSE(scene->effects.runs(effects::kTextures));
    scene->integrator->prepare(*scene);  // as render() does: the albedo table is made here
    INFO(c.file << (c.overrides.size() > 1 ? ", camera inside" : ""));
    const FilmSettings& fs = scene->film;
    int hits = 0, mismatches = 0;
    for (int y = 0; y < fs.height; ++y)
      for (int x = 0; x < fs.width; ++x) {
        Ray ray = scene->camera->generateRay({x + 0.3f, y + 0.7f}, {0.5f, 0.5f});
        SampleStream samples(0, 0, 0);
        RayCounters counters;
        CameraRay camera;
        camera.ray = ray;
        CameraSample cs = scene->integrator->trace(*scene, camera, samples, counters);
        Ray r = ray;
        RayHit rh;
        if (!intersectSurface(*scene, r, rh)) {
          CHECK(cs.alpha == 0);
          continue;
        }
        ++hits;
        ShadedHit s = shadeHit(*scene, r, RayDifferential(), rh);
        Color albedo = s.object->material->diffuse(s.sc);
        bool same = cs.alpha == 1 && sameBits(cs.radiance, albedo) && sameBits(cs.albedo, albedo) &&
                    sameBits(cs.normal, s.sc.n) && sameBits(cs.depth, scene->camera->depth(s.hit.p));
        if (!same) ++mismatches;
      }
    CHECK(hits > fs.width * fs.height / 4);
    CHECK(mismatches == 0);
  }
}
