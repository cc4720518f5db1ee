// Prototypes, instances and the frame (core/scene/instances.h).
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "core/error.h"
#include "core/integrators/shading.h"
#include "core/render/renderer.h"
#include "core/textures/texture.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

// A lumpy, asymmetric ball (so that rotations show): a UV sphere of 16 x 8 quads with
// (u, v) and vertex normals, stretched and dented, written once into the build tree.
// ctest runs the cases of this file as parallel processes that all use the same file: each
// writes its own copy and renames it into place, so no reader ever sees a half-written one.
std::string ballFile() {
  static std::string path = [] {
    std::filesystem::path dir = std::filesystem::path(LANCER_BINARY_DIR) / "test-instances";
    std::filesystem::create_directories(dir);
    std::filesystem::path file = dir / "ball.obj";
    std::ostringstream out;
    const int nu = 16, nv = 8;
    for (int j = 0; j <= nv; ++j)
      for (int i = 0; i <= nu; ++i) {
        double u = double(i) / nu, v = double(j) / nv;
        double phi = 2 * M_PI * u, theta = M_PI * v;
        double bump = 1 + 0.25 * std::cos(3 * phi) * std::sin(theta);
        double x = std::sin(theta) * std::cos(phi), y = -std::cos(theta), z = std::sin(theta) * std::sin(phi);
        out << "v " << 1.2 * x * bump << " " << 0.7 * y << " " << 0.9 * z * bump + 0.2 * y * y << "\n";
        out << "vt " << u << " " << v << "\n";
        out << "vn " << x / 1.2 << " " << y / 0.7 << " " << z / 0.9 << "\n";
      }
    auto index = [&](int i, int j) { return j * (nu + 1) + i + 1; };
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        int a = index(i, j), b = index(i + 1, j), c = index(i + 1, j + 1), d = index(i, j + 1);
        if (j > 0)
          out << "f " << a << "/" << a << "/" << a << " " << c << "/" << c << "/" << c << " " << b << "/" << b
              << "/" << b << "\n";
        if (j < nv - 1)
          out << "f " << a << "/" << a << "/" << a << " " << d << "/" << d << "/" << d << " " << c << "/" << c
              << "/" << c << "\n";
      }
    std::filesystem::path own = dir / ("ball." + std::to_string(::getpid()) + ".obj");
    std::ofstream(own) << out.str();
    std::filesystem::rename(own, file);
    return file.string();
  }();
  return path;
}

// The transform of object k of n: a 10 x 10 x 10 grid, each turned about its own axis and
// scaled (non-uniformly for every seventh); extraDegrees turns each further (controls).
Json placement(int k, double extraDegrees = 0) {
  int x = k % 10, y = (k / 10) % 10, z = k / 100;
  double angle = 37.0 * k + extraDegrees;
  Json scale = k % 7 == 0 ? Json::array({0.8, 0.5, 0.65}) : Json(0.55 + 0.03 * (k % 5));
  return Json::array(
      {Json::object({{"scale", scale}}),
       Json::object({{"rotate", Json::array({std::sin(k), 1.0, std::cos(3.0 * k), angle})}}),
       Json::object({{"translate", Json::array({2.2 * x - 9.9, 2.2 * y - 9.9, 2.2 * z - 9.9})}})});
}

Json baseScene() {
  return Json::parse(R"({
    "camera": {"type": "perspective", "position": [8, 12, 44], "look_at": [0, 0, 0], "fov": 40},
    "film": {"width": 96, "height": 72, "spp": 1, "jitter": false},
    "lights": [{"type": "directional", "direction": [-1, -2, -1.5], "intensity": 2},
               {"type": "ambient", "intensity": 0.1}],
    "materials": {"m": {"type": "phong", "kd": [0.6, 0.5, 0.4], "ks": 0.3, "shininess": 30}}})");
}

Json copiesScene(int n) {
  Json scene = baseScene();
  scene["objects"] = Json::array();
  for (int k = 0; k < n; ++k)
    scene["objects"].push_back(
        {{"type", "mesh"}, {"file", ballFile()}, {"material", "m"}, {"transform", placement(k)}});
  return scene;
}

Json instancesScene(int n, double extraDegrees = 0) {
  Json scene = baseScene();
  scene["prototypes"] = {
      {"ball", Json::array({{{"type", "mesh"}, {"file", ballFile()}, {"material", "m"}}})}};
  scene["objects"] = Json::array();
  for (int k = 0; k < n; ++k)
    scene["objects"].push_back(
        {{"type", "instance"}, {"prototype", "ball"}, {"transform", placement(k, extraDegrees)}});
  return scene;
}

std::unique_ptr<RenderScene> load(const Json& json) {
  return loadSceneJson(json, "test", LANCER_SOURCE_DIR);
}

std::vector<float> rgb(const RenderScene& scene) {
  RenderControl control;
  ImageChannels image = render(scene, {0, 0}, control).film.resolve(1, scene.film.aovs);
  size_t channels = image.channelNames.size();
  std::vector<float> out;
  for (size_t p = 0; p < size_t(image.width) * size_t(image.height); ++p)
    for (size_t c = 0; c < 3; ++c) out.push_back(image.pixels[p * channels + c]);
  return out;
}

struct Difference {
  double mean = 0;      // mean |a - b| over every channel
  double fraction = 0;  // of the pixels with a channel differing by more than 0.01
};

Difference compare(const std::vector<float>& a, const std::vector<float>& b) {
  Difference d;
  size_t differing = 0;
  for (size_t p = 0; p < a.size() / 3; ++p) {
    bool differs = false;
    for (size_t c = 0; c < 3; ++c) {
      double e = std::abs(double(a[3 * p + c]) - double(b[3 * p + c]));
      d.mean += e;
      differs |= e > 0.01;
    }
    differing += differs;
  }
  d.mean /= double(a.size());
  d.fraction = double(differing) / double(a.size() / 3);
  return d;
}

}  // namespace

// 1,000 instances of a 224-triangle mesh render like 1,000 copies of it (96 x 72, whitted
// with shadows): mean |difference| under 5e-4 and at most 0.5% of the pixels off by more
// than 0.01 (silhouette pixels, where the float transforms of Embree's instances and of the
// copied vertices round differently, and the shading normals of the non-uniformly scaled
// ones, see Instances.HitMatchesACopy). Control: the instances each turned 15 degrees more
// differ on over 5% of the pixels. Embree's memory (its memory monitor, after the build)
// for the instances stays under a tenth of the copies' and under one copy of the mesh plus
// 256 bytes per instance (measured: 20.2 MB, 157 kB, one copy 23 kB); the figures are printed.
TEST_CASE("Instances.ThousandInstancesRenderLikeThousandCopies") {
  const int n = 1000;
  auto copies = load(copiesScene(n));
  auto instances = load(instancesScene(n));
  auto one = load(copiesScene(1));
  REQUIRE(copies->objects.size() == size_t(n));
  REQUIRE(instances->objects.size() == size_t(n));
  REQUIRE(instances->prototypes.size() == 1);
  REQUIRE(instances->prototypes[0]->objects.size() == 1);

  std::vector<float> a = rgb(*copies), b = rgb(*instances);
  Difference same = compare(a, b);
  auto turned = load(instancesScene(n, 15));
  Difference control = compare(a, rgb(*turned));
  size_t lit = 0;
  for (float v : a) lit += v > 0.05f;

  int64_t copiesBytes = copies->embree->memoryBytes(), instancesBytes = instances->embree->memoryBytes(),
          oneBytes = one->embree->memoryBytes();
  std::printf(
      "1000 copies vs 1000 instances: mean |diff| %.3g, %.3g%% of pixels off by > 0.01 (control, turned "
      "15 deg: %.3g, %.3g%%)\n",
      same.mean, 100 * same.fraction, control.mean, 100 * control.fraction);
  std::printf(
      "Embree memory: 1000 copies %lld bytes, 1000 instances %lld bytes (%.1fx less), one copy %lld bytes\n",
      (long long)copiesBytes, (long long)instancesBytes, double(copiesBytes) / double(instancesBytes),
      (long long)oneBytes);
  CHECK(lit > a.size() / 10);  // the balls fill the view
  CHECK(same.mean < 5e-4);
  CHECK(same.fraction <= 0.005);
  CHECK(control.fraction > 0.05);
  CHECK(instancesBytes * 10 < copiesBytes);
  CHECK(instancesBytes < oneBytes + int64_t(n) * 256);
}

// A hit on an instance gives what the same object placed by a copy gives: p, the normals,
// (u, v), objectP, the tangents and the normal derivatives of a mesh with (u, v) and vertex
// normals, and of a sphere, over 24 x 12 rays. Under rotation, uniform scale and
// translation: p to 1e-5 of its size (and off the surface no more than the pErrors), normals to
// 1e-5, tangents and normal derivatives to 1e-4 relative (where both hit the same triangle).
// Under a non-uniform scale the same for p, ng and the tangents, but not for ns, because a copy
// interpolates its normalised world vertex normals while an instance maps the normalised
// interpolated prototype normal (equal only under similarities; measured 0.08 on this coarse
// mesh), so they are reported, not held to a bound. Control: an instance placed 1e-2
// further along x gives p off by more than its tolerance.
TEST_CASE("Instances.HitMatchesACopy") {
  for (bool similarity : {true, false}) {
    Json transform =
        similarity
            ? Json::parse(R"([{"scale": 1.3}, {"rotate": [1, 2, 3, 40]}, {"translate": [0.5, -0.2, 0.3]}])")
            : Json::parse(
                  R"([{"scale": [1.3, 0.6, 0.9]}, {"rotate": [1, 2, 3, 40]}, {"translate": [0.5, -0.2, 0.3]}])");
    Json sphereTransform =
        Json::parse(R"([{"scale": 0.7}, {"rotate": [0, 1, 0, 30]}, {"translate": [2.5, 0, 0]}])");
    auto build = [&](bool instanced, double shift) {
      Json scene =
          Json::parse(R"({"camera": {"type": "perspective", "position": [0, 0, 10], "look_at": [0, 0, 0]},
                                   "film": {"width": 8, "height": 8}})");
      Json mesh = {{"type", "mesh"}, {"file", ballFile()}};
      Json sphere = Json::parse(R"({"type": "sphere", "center": [0.2, 0.1, 0], "radius": 0.8})");
      Json t = transform;
      t.push_back({{"translate", Json::array({shift, 0, 0})}});
      if (instanced) {
        scene["prototypes"] = {{"p", Json::array({mesh})}, {"s", Json::array({sphere})}};
        scene["objects"] =
            Json::array({{{"type", "instance"}, {"prototype", "p"}, {"transform", t}},
                         {{"type", "instance"}, {"prototype", "s"}, {"transform", sphereTransform}}});
      } else {
        mesh["transform"] = t;
        sphere["transform"] = sphereTransform;
        scene["objects"] = Json::array({mesh, sphere});
      }
      return load(scene);
    };
    auto copy = build(false, 0), instance = build(true, 0), shifted = build(true, 1e-2);
    int compared = 0, edges = 0;
    double worstP = 0, worstNg = 0, worstNs = 0, worstT = 0, worstDn = 0, controlP = 1e30;
    auto rel = [](const Vec3f& x, const Vec3f& y) {
      return double(length(x - y)) / std::max(1e-3, double(std::max(length(x), length(y))));
    };
    for (int i = 0; i < 24; ++i)
      for (int j = 0; j < 12; ++j) {
        Ray ray;
        ray.origin = Vec3f(0.3f, 0.2f, 10);
        Vec3f target(-1.6f + 0.2f * float(i), -1.2f + 0.2f * float(j), 0);
        ray.direction = normalize(target - ray.origin);
        RayHit a, b, c;
        bool hitA = copy->accelerator->intersect(ray, a), hitB = instance->accelerator->intersect(ray, b);
        INFO("similarity " << similarity << " ray " << i << " " << j);
        REQUIRE(hitA == hitB);
        if (!hitA) continue;
        REQUIRE(b.instId != RayHit::kNoInstance);
        REQUIRE(b.instId == a.geomId);
        const SceneObject &oa = copy->objectOf(a), &ob = instance->objectOf(b);
        SurfaceHit sa = oa.shape->surfaceHit(ray, a), sb = ob.shape->surfaceHit(ray, b);
        oa.shape->addDerivatives(a, sa);
        ob.shape->addDerivatives(b, sb);
        double size = std::max(1.0, double(maxComponent(abs(sa.p))));
        // Both points lie on the surface within their pErrors (the rays to the prototype
        // round differently, so they may part along it).
        CHECK(std::abs(dot(sa.p - sb.p, sa.ng)) <= dot(abs(sa.ng), sa.pError + sb.pError));
        worstP = std::max(worstP, double(length(sa.p - sb.p)) / size);
        if (a.primId != b.primId) {  // a ray along an edge: the two took neighbouring triangles
          ++edges;
          continue;
        }
        worstNg = std::max(worstNg, double(length(sa.ng - sb.ng)));
        worstNs = std::max(worstNs, double(length(sa.ns - sb.ns)));
        CHECK(std::abs(sa.uv.x - sb.uv.x) <= 1e-4);
        CHECK(std::abs(sa.uv.y - sb.uv.y) <= 1e-4);
        CHECK(length(sa.objectP - sb.objectP) <= 1e-4);
        worstT = std::max({worstT, rel(sa.dpdu, sb.dpdu), rel(sa.dpdv, sb.dpdv)});
        worstDn = std::max({worstDn, rel(sa.dndu, sb.dndu), rel(sa.dndv, sb.dndv)});
        ++compared;
        if (shifted->accelerator->intersect(ray, c) && c.instId == 0 && b.instId == 0) {
          SurfaceHit sc = shifted->objectOf(c).shape->surfaceHit(ray, c);
          controlP = std::min(controlP, double(length(sc.p - sa.p)) / size);
        }
      }
    std::printf(
        "instance vs copy hits (%s): %d compared (%d on different triangles), worst |dp| %.3g, |dng| %.3g, "
        "|dns| %.3g, tangents %.3g, "
        "normal derivatives %.3g (relative); control (1e-2 shift) |dp| >= %.3g\n",
        similarity ? "similarity" : "non-uniform scale", compared, edges, worstP, worstNg, worstNs, worstT,
        worstDn, controlP);
    INFO("similarity " << similarity);
    CHECK(compared > 80);
    CHECK(edges <= 2);
    CHECK(worstP <= 1e-5);
    CHECK(worstNg <= 1e-5);
    CHECK(worstT <= 1e-4);
    if (similarity) {
      CHECK(worstNs <= 1e-5);
      CHECK(worstDn <= 1e-4);
    } else {
      CHECK(worstNs <= 0.1);  // about 6 degrees at most: see above
    }
    CHECK(controlP > 1e-5);
  }
}

// A prototype's textures are its own: the composed world-to-object maps of an instanced
// object take world vectors to the prototype object's space, here checked on the maps alone:
// the instance's inverse linear part after the prototype object's own.
TEST_CASE("Instances.ObjectSpaceThroughTheInstance") {
  auto scene = load(Json::parse(R"({
    "prototypes": {"p": [{"type": "sphere", "transform": [{"scale": 2}]}]},
    "objects": [{"type": "instance", "prototype": "p", "transform": [{"rotate": [0, 0, 1, 90]}, {"translate": [5, 0, 0]}]}]})"));
  const SceneObject& o = scene->objects[0].instanced.at(0);
  REQUIRE(o.hasTransform);
  // World +y is the instance's +x (turned 90 degrees about z), which the sphere's scale 2 halves.
  Vec3f v = o.vectorToObject(Vec3f(0, 1, 0));
  CHECK(std::abs(v.x - 0.5f) < 1e-6f);
  CHECK(std::abs(v.y) < 1e-6f);
  Vec3f n = normalize(o.normalToObject(Vec3f(0, 1, 0)));
  CHECK(std::abs(n.x - 1) < 1e-6f);
  // Control: the prototype object itself, without the instance, maps +y to +y.
  Vec3f own = scene->prototypes[0]->objects[0].vectorToObject(Vec3f(0, 1, 0));
  CHECK(std::abs(own.y - 0.5f) < 1e-6f);
}

TEST_CASE("Instances.Errors") {
  REQUIRE_THROWS_WITH(
      load(Json::parse(R"({"objects": [{"type": "instance", "prototype": "tree"}]})")),
      "test: objects[0].prototype: unknown prototype 'tree' (the scene has no \"prototypes\")");
  REQUIRE_THROWS_WITH(
      load(Json::parse(
          R"({"prototypes": {"a": [{"type": "sphere"}]}, "objects": [{"type": "instance", "prototype": "b"}]})")),
      "test: objects[0].prototype: unknown prototype 'b' (known: 'a')");
  REQUIRE_THROWS_WITH(
      load(Json::parse(
          R"({"prototypes": {"a": [{"type": "sphere"}], "b": [{"type": "instance", "prototype": "a"}]}})")),
      "test: prototypes.b[0].type: a prototype cannot hold instances (instancing is single-level)");
  REQUIRE_THROWS_WITH(load(Json::parse(R"({"materials": {"lamp": {"type": "phong", "kd": 0, "emission": 1}},
        "prototypes": {"a": [{"type": "sphere", "material": "lamp"}]}})")),
                      "test: prototypes.a[0].material: emitting materials are not supported inside "
                      "prototypes (instances are not area lights)");
  REQUIRE_THROWS_WITH(
      load(Json::parse(R"({"materials": {"m": {"type": "phong"}}, "prototypes": {"a": [{"type": "sphere"}]},
        "objects": [{"type": "instance", "prototype": "a", "material": "m"}]})")),
      "test: objects[0].material: an instance takes the materials of its prototype's objects; give them "
      "there");
  REQUIRE_THROWS_WITH(load(Json::parse(R"({"prototypes": {"a": [{"type": "sphere", "radius": -1}]}})")),
                      "test: prototypes.a[0].radius: expected a positive number, got -1");
  REQUIRE_THROWS_WITH(
      load(Json::parse(
          R"({"prototypes": {"a": [{"type": "sphere"}]}, "objects": [{"type": "instance", "prototype": "a", "colour": 1}]})")),
      "test: objects[0].colour: unknown key");
  // Control: the same scenes without the fault load.
  REQUIRE_NOTHROW(load(Json::parse(
      R"({"prototypes": {"a": [{"type": "sphere"}]}, "objects": [{"type": "instance", "prototype": "a"}]})")));
}

namespace {

// A texture that records the frame its factory saw in the build context.
int gFrameSeen = -1;

class FrameProbe final : public Texture {
 public:
  Color evaluate(const TextureQuery&) const override { return Color(1.f); }
  Color maxValue() const override { return Color(1.f); }
};

}  // namespace

LANCER_REGISTER_TYPE(Texture, "test_frame_probe",
                     [](const Params&, BuildContext& context) -> std::unique_ptr<Texture> {
                       gFrameSeen = context.frame();
                       return std::make_unique<FrameProbe>();
                     });

// "frame" (default 0) reaches the parts through BuildContext::frame(), and the scene keeps
// it; --set frame=N (what --frame N does) overrides it. Control: negative and fractional
// frames are refused.
TEST_CASE("Frame.ReachesThePartsThroughTheBuildContext") {
  auto scene = [](const std::string& frame, std::vector<std::string> overrides = {}) {
    return loadSceneJson(Json::parse(R"({"textures": {"probe": {"type": "test_frame_probe"}})" + frame + "}"),
                         "test", LANCER_SOURCE_DIR, overrides);
  };
  gFrameSeen = -1;
  CHECK(scene("")->frame == 0);
  CHECK(gFrameSeen == 0);
  CHECK(scene(R"(, "frame": 12)")->frame == 12);
  CHECK(gFrameSeen == 12);
  CHECK(scene(R"(, "frame": 12)", {"frame=30"})->frame == 30);
  CHECK(gFrameSeen == 30);
  REQUIRE_THROWS_WITH(scene(R"(, "frame": -1)"), "test: frame: expected an integer >= 0, got -1");
  REQUIRE_THROWS_WITH(scene(R"(, "frame": 1.5)"), "test: frame: expected an integer >= 0, got 1.5");
}
