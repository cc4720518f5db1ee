#include "core/loader/scene_loader.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include "core/analysis/effects.h"
#include "core/error.h"
#include "core/integrators/integrator.h"
#include "core/lights/area_light.h"
#include "core/loader/animation.h"
#include "core/loader/json_path.h"
#include "core/media/media_params.h"
#include "core/plugin/build_context.h"
#include "core/sampling/sample_stream.h"
#include "core/scene/instances.h"

namespace lancer {

namespace {

using Clock = std::chrono::steady_clock;

class PhaseTimer {
 public:
  explicit PhaseTimer(Scene& scene) : scene_(scene), start_(Clock::now()) {}
  void end(const std::string& phase) {
    auto now = Clock::now();
    scene_.phaseSeconds[phase] += std::chrono::duration<double>(now - start_).count();
    if (std::find(scene_.phaseOrder.begin(), scene_.phaseOrder.end(), phase) == scene_.phaseOrder.end())
      scene_.phaseOrder.push_back(phase);
    start_ = now;
  }

 private:
  Scene& scene_;
  Clock::time_point start_;
};

std::string fnv1a(const std::string& text) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ULL;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// Every "type" the scene names, with the category it belongs to, so that the plugins
// are resolved (and loaded) before anything is built.
void requireTypes(const Params& root, Scene& scene) {
  auto need = [&](TypeCategory category, const Params& p) {
    if (!p.has("type")) return;
    std::string type = p.string("type");
    std::string plugin = PluginLoader::global().require(category, type, p.file() + ": " + p.pathOf("type"));
    if (!plugin.empty()) scene.plugins[plugin].insert(type);
  };
  auto eachEntry = [&](const char* key, TypeCategory category) {
    if (!root.has(key)) return;
    const Json& table = root.raw(key);
    if (!table.is_object()) return;  // reported with its path when built
    for (auto it = table.begin(); it != table.end(); ++it)
      if (it->is_object()) need(category, Params(*it, root.file(), std::string(key) + "." + it.key()));
  };
  auto eachItem = [&](const char* key, TypeCategory category) {
    if (!root.has(key) || !root.raw(key).is_array()) return;
    for (const Params& p : root.objects(key)) {
      if (!p.has("type")) continue;
      need(category, p);
      if (p.has("shape") && p.raw("shape").is_object()) need(TypeCategory::Shape, p.object("shape"));
    }
  };
  eachEntry("textures", TypeCategory::Texture);
  eachEntry("materials", TypeCategory::Material);
  eachEntry("media", TypeCategory::Medium);
  eachItem("lights", TypeCategory::Light);
  eachItem("objects", TypeCategory::Shape);
  eachItem("passes", TypeCategory::Pass);
  if (root.has("integrator") && root.raw("integrator").is_object())
    need(TypeCategory::Integrator, root.object("integrator"));
  if (root.has("accelerator") && root.raw("accelerator").is_object()) {
    Params ap = root.object("accelerator");
    if (ap.has("type") && ap.raw("type") != "embree") need(TypeCategory::Accelerator, ap);
  }
  if (root.has("camera") && root.raw("camera").is_object()) need(TypeCategory::Camera, root.object("camera"));
}

// "passes": [{"type": ..., "name": ...}, ...] and the passes parts required while they
// were built; a required pass whose name the scene lists already is not built twice.
void buildPasses(const Params& root, RenderScene& scene, BuildContext& context) {
  std::set<std::string> names;
  auto add = [&](std::unique_ptr<Pass> pass, const Params& p, const std::string& name) {
    pass->name = name;
    pass->type = p.string("type");
    pass->parameters = p.json().dump();
    if (!names.insert(name).second) p.fail("name", "a pass named '" + name + "' is listed twice");
    scene.passes.push_back(std::move(pass));
  };
  if (root.has("passes")) {
    std::vector<Params> list = root.objects("passes");
    for (size_t i = 0; i < list.size(); ++i) {
      std::string name = list[i].string("name", "passes[" + std::to_string(i) + "]");
      add(context.create<Pass>(TypeCategory::Pass, list[i]), list[i], name);
    }
  }
  for (const BuildContext::RequiredPass& required : context.requiredPasses()) {
    if (names.count(required.name)) continue;
    Params p(required.spec, scene.name, required.requiredBy);
    add(context.create<Pass>(TypeCategory::Pass, p), p, required.name);
  }
}

// What the film takes while it renders and is written: its sums (Film: 44 bytes a pixel, 72
// with the variance), the resolved float channels, and the writer's copy of them.
void reserveFilm(const Params& p, const FilmSettings& film, BuildContext& context) {
  bool variance = std::find(film.aovs.begin(), film.aovs.end(), "variance") != film.aovs.end();
  uint64_t channels = 4;
  for (const std::string& aov : film.aovs) channels += aov == "depth" ? 1 : 3;
  uint64_t perPixel = (variance ? 72 : 44) + 2 * channels * sizeof(float);
  context.reserveMemory(p, "", saturatingMul(uint64_t(film.width) * uint64_t(film.height), perPixel),
                        "the film (" + std::to_string(film.width) + " x " + std::to_string(film.height) +
                            ", " + std::to_string(channels) + " channels)");
}

// The sampler when the film names none (docs/sampling.md: the one with the lowest error at
// equal time on the benchmark scenes).
constexpr const char* kDefaultSampler = "zsobol";

void readFilm(const Params& p, RenderScene& scene, BuildContext& context) {
  FilmSettings& film = scene.film;
  film.width = p.integer("width", 512, 1);
  film.height = p.integer("height", 512, 1);
  film.spp = p.integer("spp", 16, 1);
  film.seed = uint64_t(p.integer("seed", 0, 0));
  // A guard against typos like 100000 x 100000, which would only fail as bad_alloc.
  constexpr int64_t kMaxPixels = int64_t(16384) * 16384;
  if (int64_t(film.width) * film.height > kMaxPixels)
    p.fail("", "expected at most " + std::to_string(kMaxPixels) + " pixels (16384 x 16384), got " +
                   std::to_string(film.width) + " x " + std::to_string(film.height));
  film.filter =
      p.choice("filter", {"box", "gaussian"}, "box") == "gaussian" ? PixelFilter::Gaussian : PixelFilter::Box;
  film.jitter = p.boolean("jitter", true);
  film.view = p.choice("view", {"standard", "raw"}, "standard");
  if (p.has("aovs")) {
    const Json& list = p.raw("aovs");
    if (!list.is_array()) p.fail("aovs", "expected a list of AOV names, got " + describeJson(list));
    film.aovs.clear();
    for (size_t i = 0; i < list.size(); ++i) {
      std::string key = "aovs[" + std::to_string(i) + "]";
      if (!list[i].is_string())
        p.fail(key, "expected one of 'albedo', 'normal', 'depth', 'variance', got " + describeJson(list[i]));
      std::string name = list[i].get<std::string>();
      if (name != "albedo" && name != "normal" && name != "depth" && name != "variance")
        p.fail(key, "expected one of 'albedo', 'normal', 'depth', 'variance', got '" + name + "'");
      if (std::find(film.aovs.begin(), film.aovs.end(), name) != film.aovs.end())
        p.fail(key, "'" + name + "' is listed twice");
      film.aovs.push_back(name);
    }
  }
  if (p.has("crop")) {
    std::vector<double> c = p.numbers("crop");
    std::string got = ", got " + describeJson(p.raw("crop"));
    if (c.size() != 4) p.fail("crop", "expected four integers [x0, y0, x1, y1]" + got);
    for (int i = 0; i < 4; ++i) {
      if (c[i] != std::floor(c[i]) || std::abs(c[i]) > 1e9)
        p.fail("crop", "expected four integers [x0, y0, x1, y1]" + got);
      film.crop[i] = int(c[i]);
    }
    if (!(0 <= film.crop[0] && film.crop[0] < film.crop[2] && film.crop[2] <= film.width &&
          0 <= film.crop[1] && film.crop[1] < film.crop[3] && film.crop[3] <= film.height))
      p.fail("crop", "expected 0 <= x0 < x1 <= width and 0 <= y0 < y1 <= height (" +
                         std::to_string(film.width) + " x " + std::to_string(film.height) + ")" + got);
    film.hasCrop = true;
  }
  Json fallback = Json::object({{"sampler", kDefaultSampler}});
  const Params named = p.has("sampler") ? p : Params(fallback, p.file(), "film");  // copies share read keys
  scene.sampler = context.createNamed<Sampler>(TypeCategory::Sampler, named, "sampler");
  film.sampler = named.string("sampler");
  p.finish();
}

ShadingMode readShading(const Params& p) {
  std::string s = p.choice("shading", {"flat", "gouraud", "phong"}, "phong");
  return s == "flat" ? ShadingMode::Flat : (s == "gouraud" ? ShadingMode::Gouraud : ShadingMode::Phong);
}

void build(const Json& json, RenderScene& scene, BuildContext& context, PhaseTimer& timer) {
  Params root(json, scene.name, "");
  if (root.has("lancer")) {
    int version = root.integer("lancer", kSceneFormatVersion, 1);
    if (version > kSceneFormatVersion)
      root.fail("lancer", "the scene has format version " + std::to_string(version) +
                              ", this lancer reads version " + std::to_string(kSceneFormatVersion));
  }
  context.setFrame(root.integer("frame", 0, 0));
  root.ignore("animation");  // already applied (core/loader/animation.h)
  scene.frame = context.frame();
  requireTypes(root, scene);
  timer.end("plugins");

  Json noFilm = Json::object();
  Params film = root.has("film") ? root.object("film") : Params(noFilm, scene.name, "film");
  readFilm(film, scene, context);
  reserveFilm(film, scene.film, context);
  scene.background = root.color("background", Color(0.f));

  Json defaultIntegrator = Json::object({{"type", "whitted"}});
  scene.integrator = root.has("integrator")
                         ? context.create<Integrator>(TypeCategory::Integrator, root.object("integrator"))
                         : context.create<Integrator>(TypeCategory::Integrator,
                                                      Params(defaultIntegrator, scene.name, "integrator"));
  scene.integratorSettings = scene.integrator->settings;

  // The camera before the media and the objects: parts that depend on the view (births
  // per screen area) read it from the context. Its "medium" is resolved once the media are built.
  std::optional<Params> cameraParams;
  if (root.has("camera")) {
    cameraParams = root.object("camera");
    cameraParams->ignore("medium");
    scene.camera = context.create<Camera>(TypeCategory::Camera, *cameraParams);
  } else {
    Json defaults = Json::object({{"type", "perspective"}});
    scene.camera = context.create<Camera>(TypeCategory::Camera, Params(defaults, scene.name, "camera"));
  }
  scene.camera->setResolution(scene.film.width, scene.film.height);
  context.setCamera(scene.camera.get());
  readMedia(root, context, scene);  // before the objects, which name media
  if (cameraParams) scene.cameraMedium = readCameraMedium(*cameraParams, scene);

  if (root.has("textures")) {
    Params table = root.object("textures");
    for (const std::string& name : table.keys()) {
      auto texture = context.create<Texture>(TypeCategory::Texture, table.object(name));
      texture->name = name;
      context.setTexture(name, texture.get());
      scene.textures.push_back(std::move(texture));
    }
  }

  std::map<std::string, const Material*> materials;
  if (root.has("materials")) {
    Params table = root.object("materials");
    for (const std::string& name : table.keys()) {
      Params mp = table.object(name);
      auto material = context.create<Material>(TypeCategory::Material, mp);
      if (material->name.empty()) material->name = name;
      materials[name] = material.get();
      scene.materials.push_back(std::move(material));
    }
  }
  const Material* defaultMaterial = nullptr;
  auto fallbackMaterial = [&]() {
    if (!defaultMaterial) {
      Json grey = Json::object({{"type", "phong"}, {"kd", 0.5}, {"name", "(default)"}});
      auto m =
          context.create<Material>(TypeCategory::Material, Params(grey, scene.name, "(default material)"));
      defaultMaterial = m.get();
      scene.materials.push_back(std::move(m));
    }
    return defaultMaterial;
  };

  // "accelerator": {"type": "embree", "robust": false}. robust selects Embree's
  // RTC_SCENE_FLAG_ROBUST (closer to watertight along shared edges, somewhat slower).
  // Any other type is a plugin accelerator, built from the objects after Embree's.
  bool robust = false;
  std::optional<Params> pluginAccelerator;
  if (root.has("accelerator")) {
    Params ap = root.object("accelerator");
    if (ap.string("type", "embree") == "embree") {
      ap.ignore("type");
      robust = ap.boolean("robust", false);
      ap.finish();
    } else {
      pluginAccelerator = ap;
    }
  }
  scene.robustTriangles = robust;
  scene.embree = std::make_unique<EmbreeScene>(robust);
  auto setObjectTransform = [](SceneObject& object, const Transform& toWorld) {
    if (toWorld.isIdentity() || toWorld.determinant() == 0) return;
    // World vectors go to object space by the inverse's linear part; normals by the
    // transpose of the forward linear part (the inverse transpose of the inverse).
    const std::array<double, 16>& f = toWorld.matrix();
    const Transform inverse = toWorld.inverse();  // held: matrix() refers into it
    const std::array<double, 16>& inv = inverse.matrix();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        object.vectorToObject.m[3 * r + c] = float(inv[4 * r + c]);
        object.normalToObject.m[3 * r + c] = float(f[4 * c + r]);
      }
    object.hasTransform = true;
  };
  auto attach = [&](SceneObject object) {
    object.geomId = object.shape->attach(*scene.embree, object.rayMask());
    if (object.geomId != scene.objects.size())
      throw Error("internal: Embree geometry ids are not sequential");
    scene.objects.push_back(std::move(object));
  };

  for (ObjectGroup& group : objectGroups(root, scene, context)) {  // the prototypes' objects, then "objects"
    const std::vector<Params>& list = group.items;
    for (size_t i = 0; i < list.size(); ++i) {
      const Params& op = list[i];
      SceneObject object;
      object.name = op.string("name", group.path + "[" + std::to_string(i) + "]");
      object.path = op.path();
      object.type = op.string("type");
      if (op.has("material") && op.string("material") == kNullMaterialName) {
        object.material = nullMaterial(scene);
      } else if (op.has("material")) {
        std::string m = op.string("material");
        auto it = materials.find(m);
        if (it == materials.end()) op.fail("material", "unknown material '" + m + "'");
        object.material = it->second;
      } else {
        object.material = fallbackMaterial();
      }
      object.shading = readShading(op);
      object.visibleToCamera = op.boolean("visible_to_camera", true);
      object.castsShadows = op.boolean("casts_shadows", true);
      readObjectMedia(op, scene, object);
      object.shape = context.create<Shape>(TypeCategory::Shape, op);
      if (op.has("transform")) setObjectTransform(object, readTransform(op, "transform"));
      if (object.shading == ShadingMode::Gouraud && !object.shape->triangleMesh())
        context.note(object.name + ": " + object.shape->describe() +
                     " has no vertices; shading gouraud falls back to phong");
      else if (object.shading == ShadingMode::Gouraud && object.material->normalPerturbation.enabled())
        context.note(object.name +
                     ": its material perturbs the normal, which has no per-vertex value; shading gouraud "
                     "lights it per hit (as phong)");
      expandInstance(op, object);
      if (group.prototype)
        addToPrototype(group, std::move(object), op, context);
      else
        attach(std::move(object));
    }
  }

  if (root.has("lights")) {
    for (const Params& lp : root.objects("lights")) {
      // The shadow method first (core/lights/shadow_method.h): it reads its own keys from
      // the light's Params, which the light's factory then finishes.
      std::unique_ptr<ShadowMethod> method;
      if (lp.has("shadow_method")) {
        method = context.createNamed<ShadowMethod>(kShadowMethodCategory, lp, "shadow_method");
        if (method) method->type = lp.string("shadow_method");
      }
      scene.lights.push_back(context.create<Light>(TypeCategory::Light, lp));
      if (method) {
        method->bind(*scene.lights.back(), scene.lights.size() - 1, lp, context);
        scene.lights.back()->shadowMethod = std::move(method);
      }
    }
  }
  // The visible surfaces of area lights, and a light for every emitting object.
  for (EmitterObject& emitter : context.takeEmitters()) {
    auto material = std::make_unique<EmitterMaterial>(emitter.radiance, emitter.twoSided);
    material->name = emitter.name.empty() ? "(area light)" : emitter.name;
    SceneObject object;
    object.name = object.path = material->name;
    object.shape = std::move(emitter.shape);
    object.material = material.get();
    scene.materials.push_back(std::move(material));
    attach(std::move(object));
  }
  size_t declaredObjects = root.has("objects") ? root.raw("objects").size() : 0;
  for (size_t i = 0; i < declaredObjects; ++i) {
    const SceneObject& o = scene.objects[i];
    if (!isBlack(o.material->emission)) {
      auto light = std::make_unique<AreaLight>(o.shape.get(), o.material->emission, o.material->twoSided, 1);
      light->name = o.name;
      scene.lights.push_back(std::move(light));
    }
  }
  buildPasses(root, scene, context);
  scene.imagePasses = context.takeImagePasses();
  root.finish();
  scene.notes = context.notes();
  scene.assets = context.assets();
  scene.inputFiles = context.resolvedFiles();
  timer.end("build");

  scene.embree->commit();
  scene.accelerator = scene.embree.get();
  timer.end("bvh");
  if (pluginAccelerator) {
    scene.pluginAccelerator = context.create<Accelerator>(TypeCategory::Accelerator, *pluginAccelerator);
    scene.pluginAccelerator->build(scene);
    scene.accelerator = scene.pluginAccelerator.get();
    timer.end("accelerator");
  }
  scene.plugins = context.pluginTypes();  // after the accelerator, whose plugin is a type too
}

}  // namespace

void applyOverride(nlohmann::ordered_json& json, const std::string& assignment) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw Error("--set " + assignment + ": expected KEY=VALUE, e.g. film.width=256");
  std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  nlohmann::ordered_json value;
  try {
    value = nlohmann::ordered_json::parse(text);
  } catch (const nlohmann::json::exception&) {
    value = text;  // a bare word (or a number beyond a double, 1e400): a string
  }
  setJsonPath(json, key, std::move(value), "--set " + assignment);
}

namespace {

// parsed: the JSON came from parseJsonText, which checked it; the --set values applied on
// top did not, so then the whole is checked again (a walk, beside the build's cost).
std::unique_ptr<RenderScene> loadJson(nlohmann::ordered_json json, const std::string& name,
                                      const std::filesystem::path& baseDir,
                                      const std::vector<std::string>& overrides, uint64_t maxMemory,
                                      bool parsed) {
  auto scene = std::make_unique<RenderScene>();
  scene->name = name;
  PhaseTimer timer(*scene);
  for (const std::string& o : overrides) applyOverride(json, o);
  applyAnimation(json, name);  // after --set: a --set frame=N picks the frame
  if (!parsed || !overrides.empty() || json.contains("animation")) checkJsonValues(json, name);
  scene->json = json;
  scene->hash = fnv1a(json.dump());
  AssetCache::global().limitBytes();  // a bad $LANCER_ASSET_CACHE fails here, not at a scene key
  BuildContext context(name, baseDir, maxMemory);
  try {
    build(scene->json, *scene, context, timer);
  } catch (const Cancelled&) {
    throw;
  } catch (const Error& e) {
    if (std::string origin = animationOrigin(scene->json, e.what()); !origin.empty())
      throw Error(e.what() + origin);
    throw;
  }
  analyseEffects(*scene, *scene->integrator);
  // A pass whose effect the analysis turned down (a light's deep shadow map in a scene
  // with no hair) is not run: its entry in the report says why.
  std::erase_if(scene->passes, [&](const std::unique_ptr<Pass>& pass) {
    const Effect* effect = scene->effects.find("pass " + pass->name);
    return effect && !effect->runs;
  });
  timer.end("analyse");
  return scene;
}

}  // namespace

std::unique_ptr<RenderScene> loadSceneJson(nlohmann::ordered_json json, const std::string& name,
                                           const std::filesystem::path& baseDir,
                                           const std::vector<std::string>& overrides, uint64_t maxMemory) {
  return loadJson(std::move(json), name, baseDir, overrides, maxMemory, false);
}

std::unique_ptr<RenderScene> loadSceneText(const std::string& text, const std::string& name,
                                           const std::filesystem::path& baseDir,
                                           const std::vector<std::string>& overrides, uint64_t maxMemory,
                                           JsonLines lines) {
  return loadJson(parseJsonText(text, name, lines), name, baseDir, overrides, maxMemory, true);
}

std::unique_ptr<RenderScene> loadSceneFile(const std::string& path, const std::vector<std::string>& overrides,
                                           uint64_t maxMemory) {
  auto start = Clock::now();
  // Only regular files, and not beyond kMaxSceneFileBytes: /dev/zero or a FIFO as the
  // scene would be read until memory runs out.
  std::error_code ec;
  auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) throw Error(path + ": cannot open scene file");
  if (std::filesystem::is_directory(status)) throw Error(path + ": cannot open scene file: is a directory");
  if (!std::filesystem::is_regular_file(status))
    throw Error(path + ": cannot open scene file: not a regular file");
  auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxSceneFileBytes)
    throw Error(path + ": scene file of " + std::to_string(size >> 20) + " MiB, beyond the " +
                std::to_string(kMaxSceneFileBytes >> 20) +
                " MiB a scene may have (put meshes in mesh files)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open scene file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  auto json = parseJsonText(buffer.str(), path);
  double parseSeconds = std::chrono::duration<double>(Clock::now() - start).count();
  std::filesystem::path base = std::filesystem::absolute(path).parent_path();
  auto scene = loadJson(std::move(json), path, base, overrides, maxMemory, true);
  scene->phaseSeconds["parse"] += parseSeconds;
  scene->phaseOrder.insert(scene->phaseOrder.begin(), "parse");
  return scene;
}

}  // namespace lancer
