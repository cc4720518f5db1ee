#include "core/render/report.h"

#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/media/medium.h"

namespace lancer {

size_t peakMemoryBytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return size_t(usage.ru_maxrss) * 1024;  // ru_maxrss is in KiB on Linux
}

nlohmann::ordered_json sceneReport(const Scene& scene) {
  nlohmann::ordered_json r;
  r["lancer"] = LANCER_VERSION;
  r["scene"] = scene.name;
  r["scene_hash"] = scene.hash;
  const FilmSettings& f = scene.film;
  r["settings"] = {{"width", f.width},
                   {"height", f.height},
                   {"spp", f.spp},
                   {"seed", f.seed},
                   {"sampler", f.sampler},
                   {"filter", f.filter == PixelFilter::Box ? "box" : "gaussian"},
                   {"aovs", f.aovs},
                   {"integrator", scene.integratorSettings.type},
                   {"max_depth", scene.integratorSettings.maxDepth},
                   {"min_contribution", scene.integratorSettings.minContribution},
                   {"accelerator", scene.accelerator ? scene.accelerator->describe() : "none"},
                   {"frame", scene.frame}};
  r["objects"] = scene.objects.size();
  r["lights"] = scene.lights.size();
  // Only when there are media: the reports of scenes without stay as they were.
  if (!scene.media.empty()) {
    auto& media = r["media"] = nlohmann::ordered_json::array();
    for (const auto& m : scene.media) media.push_back({{"name", m->name}, {"description", m->describe()}});
  }
  auto& effects = r["effects"] = nlohmann::ordered_json::array();
  for (const Effect& e : scene.effects.list())
    effects.push_back({{"name", e.name}, {"runs", e.runs}, {"why", e.why}});
  auto& plugins = r["plugins"] = nlohmann::ordered_json::array();
  for (const auto& [name, types] : scene.plugins) plugins.push_back({{"name", name}, {"types", types}});
  // The passes the render will run (loading runs none; the render report adds times).
  auto& passes = r["passes"] = nlohmann::ordered_json::array();
  for (const auto& p : scene.passes)
    passes.push_back({{"name", p->name}, {"type", p->type}, {"cacheable", p->cacheable()}});
  for (const auto& p : scene.imagePasses)
    passes.push_back({{"name", p->name}, {"type", p->type}, {"cacheable", false}, {"stage", "after_image"}});
  r["notes"] = scene.notes;
  if (!scene.assets.empty()) {  // only then: the reports of scenes without stay as they were
    auto& assets = r["assets"] = nlohmann::ordered_json::array();
    for (const AssetUse& a : scene.assets)
      assets.push_back({{"kind", a.kind}, {"file", a.file}, {"reused", a.reused}});
  }
  auto& phases = r["phases_seconds"] = nlohmann::ordered_json::object();
  for (const std::string& p : scene.phaseOrder) phases[p] = scene.phaseSeconds.at(p);
  r["peak_memory_bytes"] = peakMemoryBytes();
  return r;
}

nlohmann::ordered_json renderReport(const Scene& scene, const RenderResult& result) {
  nlohmann::ordered_json r = sceneReport(scene);
  r["settings"]["spp"] = result.spp;
  r["settings"]["threads"] = result.threads;
  r["phases_seconds"]["passes"] = result.passSeconds;
  r["phases_seconds"]["render"] = result.seconds;
  if (!scene.imagePasses.empty()) r["phases_seconds"]["image_passes"] = result.imagePassSeconds;
  auto& passes = r["passes"] = nlohmann::ordered_json::array();
  for (const PassRecord& p : result.passes) {
    r["phases_seconds"]["pass " + p.name] = p.seconds;  // each pass is a phase of its own
    passes.push_back({{"name", p.name},
                      {"type", p.type},
                      {"seconds", p.seconds},
                      {"cacheable", p.cacheable},
                      {"reused", p.reused},
                      {"key", p.key},
                      {"stage", p.afterImage ? "after_image" : "before_image"}});
    if (!p.summary.is_null()) passes.back()["result"] = p.summary;
  }
  const RayCounters& c = result.rays;
  uint64_t total = c.camera + c.shadow + c.reflection + c.refraction + c.transparency + c.medium;
  r["rays"] = {{"camera", c.camera},
               {"shadow", c.shadow},
               {"reflection", c.reflection},
               {"refraction", c.refraction},
               {"transparency", c.transparency},
               {"medium_scattering", c.medium},
               {"total", total},
               {"invalid_rejected", c.invalid}};
  r["rays_per_second"] = result.seconds > 0 ? double(total) / result.seconds : 0.0;
  r["nonfinite_samples"] = c.nonFinite;
  r["peak_memory_bytes"] = peakMemoryBytes();
  return r;
}

void writeJsonFile(const nlohmann::ordered_json& json, const std::string& path) {
  std::filesystem::path target(path);
  // PID plus a counter, as the images' temporaries (core/image/image_io.cpp): two renders of
  // one process (Python threads) writing the same report must not share a temporary.
  static std::atomic<unsigned> counter{0};
  std::filesystem::path temp =
      target.parent_path() / ("." + target.filename().string() + ".tmp-" + std::to_string(getpid()) + "-" +
                              std::to_string(counter++));
  {
    std::ofstream out(temp);
    if (!out) throw Error(path + ": cannot write the report");
    out << json.dump(2) << "\n";
    if (!out) {
      std::filesystem::remove(temp);
      throw Error(path + ": cannot write the report");
    }
  }
  std::error_code ec;
  std::filesystem::rename(temp, target, ec);
  if (ec) {
    std::filesystem::remove(temp);
    throw Error(path + ": cannot write the report: " + ec.message());
  }
}

}  // namespace lancer
