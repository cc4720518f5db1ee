// Reeves particle systems: the fire of scenes/fire.json's roof with 100,000 particles born
// per frame (variation 25,000, lifetime 22 +- 8 frames), at a frame where births and deaths
// balance. Prints, for one frame:
//   - simulate: the frame simulated alone (births of the frames that can live at it), its
//     particles alive and their memory;
//   - points: drawn into a 512 x 384 image as points and as streaks (camera.shutter [-0.5, 0.5]);
//   - grid: rasterized into density and emission grids at two voxel sizes (OpenVDB point
//     tools), the grids' active voxels and memory, the mass conservation error;
//   - render: scenes/fire.json at that birth rate through the whole engine (load, which
//     simulates, then render(): tiles and the image pass), at 512 x 384 and 4 spp, with
//     the process's peak memory;
//   - the law: births over 20,000 frames against MP and VP^2/3 + 1/6.
// Times are the best of 3 (2 threads by default). The last line is one JSON object.
//
//   lancer_bench_particles [--births N] [--frame F] [--threads N]
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "core/camera/camera.h"
#include "core/film/film.h"
#include "core/loader/scene_loader.h"
#include "core/plugin/build_context.h"
#include "core/render/film_layer.h"
#include "core/render/renderer.h"
#include "core/render/report.h"
#include "plugins/volumes/particle_grids.h"
#include "plugins/volumes/particle_points.h"
#include "plugins/volumes/particle_system.h"

using namespace lancer;
using namespace lancer::particles;

namespace {

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

template <typename F>
double best(F&& f, int runs = 3) {
  double t = 1e30;
  for (int i = 0; i < runs; ++i) {
    auto start = std::chrono::steady_clock::now();
    f();
    t = std::min(t, seconds(start));
  }
  return t;
}

double mib(uint64_t bytes) {
  return double(bytes) / (1024.0 * 1024.0);
}

}  // namespace

int main(int argc, char** argv) {
  int births = 100000, frame = 40, threads = 2;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--births")) births = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--frame")) frame = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
  }
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);

  std::ifstream in(LANCER_SOURCE_DIR "/scenes/fire.json");
  Json scene = Json::parse(in);
  Json& fire = scene["media"]["roof_fire"];
  fire["birth"]["mean"] = births;
  fire["birth"]["variation"] = births / 4;
  scene["media"].erase("window_fire");
  scene["frame"] = frame;
  scene["film"]["width"] = 512;
  scene["film"]["height"] = 384;
  Spec spec = readSpec(Params(fire, "fire.json", "media.roof fire"));

  Frame particles;
  double simulate_s = best([&] { particles = simulate(spec, frame, 0); });
  const size_t alive = particles.particles.size();
  const double particleMiB = mib(alive * sizeof(Particle));
  std::printf("fire: %d births a frame, frame %d, %d threads\n", births, frame, threads);
  std::printf("simulate   %8.3f s   %zu alive of %lld born in the window, %.1f MiB of particles\n",
              simulate_s, alive, (long long)particles.simulatedBirths, particleMiB);

  BuildContext context("bench", LANCER_SOURCE_DIR);
  Params cameraParams(scene["camera"], "fire.json", "camera");
  auto camera = context.create<Camera>(TypeCategory::Camera, cameraParams);
  camera->setResolution(512, 384);
  Json streakCameraJson = scene["camera"];
  streakCameraJson["shutter"] = {-0.5, 0.5};
  auto streakCamera =
      context.create<Camera>(TypeCategory::Camera, Params(streakCameraJson, "fire.json", "camera"));
  streakCamera->setResolution(512, 384);
  auto splat = [&](const Camera& cam) {
    Film film(512, 384, false);
    const int window[4] = {0, 0, 512, 384};
    FilmLayer layer(film, 1, window);
    splatParticles(particles, cam, 1, layer);
  };
  double points_s = best([&] { splat(*camera); });
  double streaks_s = best([&] { splat(*streakCamera); });
  std::printf("points     %8.3f s   (512 x 384)\nstreaks    %8.3f s   (shutter [-0.5, 0.5])\n", points_s,
              streaks_s);

  double mass = 0;
  for (const Particle& p : particles.particles) mass += particleMass(p);
  nlohmann::ordered_json gridsJson = nlohmann::ordered_json::array();
  for (float voxel : {0.05f, 0.02f}) {
    VolumeGrids grids;
    double t = best([&] { grids = rasterize(particles, voxel, "bench"); });
    double error = std::abs(gridMass(*grids.density) - mass) / mass;
    uint64_t bytes = grids.density->memUsage() + grids.emission->memUsage();
    std::printf("grid %.2f  %8.3f s   %llu active voxels, %.1f MiB of grids, mass error %.2e\n", voxel, t,
                (unsigned long long)grids.density->activeVoxelCount(), mib(bytes), error);
    gridsJson.push_back({{"voxel", voxel},
                         {"seconds", t},
                         {"active_voxels", grids.density->activeVoxelCount()},
                         {"grid_mib", mib(bytes)},
                         {"mass_error", error}});
  }

  // The whole engine: load (simulates) and render.
  particles = Frame();
  auto start = std::chrono::steady_clock::now();
  auto loaded = loadSceneJson(scene, "fire.json", LANCER_SOURCE_DIR);
  double load_s = seconds(start);
  RenderControl control;
  RenderOptions options;
  options.threads = threads;
  RenderResult result = render(*loaded, options, control);
  size_t peak = peakMemoryBytes();
  std::printf(
      "render     load %.3f s (simulation included), tiles %.3f s, image pass %.3f s; frame %.3f s; "
      "peak memory %.1f MiB\n",
      load_s, result.seconds, result.imagePassSeconds,
      load_s + result.passSeconds + result.seconds + result.imagePassSeconds, mib(peak));

  // The law.
  Spec law = spec;
  const int frames = 20000;
  double sum = 0, sum2 = 0;
  for (int f = 0; f < frames; ++f) {
    double n = double(birthCount(law, f, 0));
    sum += n, sum2 += n * n;
  }
  double mean = sum / frames, variance = (sum2 - sum * mean) / (frames - 1);
  double lawVariance = spec.births.variation * spec.births.variation / 3 + 1.0 / 6;
  std::printf(
      "law        mean %.1f (MP %.1f), variance %.4g (VP^2/3 + 1/6 = %.4g, ratio %.4f) over %d frames\n",
      mean, spec.births.mean, variance, lawVariance, variance / lawVariance, frames);

  nlohmann::ordered_json j = {{"births_per_frame", births},
                              {"frame", frame},
                              {"threads", threads},
                              {"alive", alive},
                              {"simulate_seconds", simulate_s},
                              {"particles_mib", particleMiB},
                              {"points_seconds", points_s},
                              {"streaks_seconds", streaks_s},
                              {"grids", gridsJson},
                              {"load_seconds", load_s},
                              {"tiles_seconds", result.seconds},
                              {"image_pass_seconds", result.imagePassSeconds},
                              {"peak_memory_mib", mib(peak)},
                              {"law_mean", mean},
                              {"law_variance_ratio", variance / lawVariance}};
  std::printf("%s\n", j.dump().c_str());
  return 0;
}
