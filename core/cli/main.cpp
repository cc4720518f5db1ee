// lancer's command line:
//   lancer render SCENE -o OUT.exr [--preview OUT.png] [--spp N] [--threads N] [--frame N] [--set KEY=VALUE
//   ...] lancer info SCENE [--frame N] [--set KEY=VALUE ...] lancer bench accuracy SCENE [--out DIR] [--spp
//   1,4,16,64] [--max-depth 2,3,5,8]
//        [--min-contribution 0,0.01,0.1] [--integrators whitted,path] [--reference-spp N]
//        [--reference-max-depth N] [--scale F] [--threads N] [--set KEY=VALUE ...]
// Exit codes: 0 success, 1 error (one line on stderr), 130 interrupted (SIGINT).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <thread>
#include <type_traits>

#include "core/bench/accuracy.h"
#include "core/cli/progress.h"
#include "core/error.h"
#include "core/loader/scene_loader.h"
#include "core/render/output.h"
#include "core/render/report.h"

namespace {

lancer::RenderControl* g_control = nullptr;
std::atomic<bool> g_interrupted{false};

void onInterrupt(int) {
  g_interrupted = true;
  if (g_control) g_control->cancel = true;
}

int renderCommand(const std::string& scenePath, const lancer::OutputPaths& paths, int spp, int threads,
                  const std::vector<std::string>& overrides) {
  auto scene = lancer::loadSceneFile(scenePath, overrides);
  lancer::checkOutputPaths(paths);  // before the render, not after it
  if (g_interrupted) throw lancer::Cancelled();
  lancer::RenderControl control;
  g_control = &control;
  lancer::RenderOptions options{spp, threads};
  int effectiveSpp = spp > 0 ? spp : scene->film.spp;

  // The render runs on a worker so that this thread can draw progress and notice SIGINT.
  std::exception_ptr failure;
  std::unique_ptr<lancer::RenderResult> result;
  std::atomic<bool> finished{false};
  std::thread worker([&] {
    try {
      result = std::make_unique<lancer::RenderResult>(lancer::render(*scene, options, control));
    } catch (...) {
      failure = std::current_exception();
    }
    finished = true;
  });
  lancer::ProgressBar bar(isatty(STDERR_FILENO));
  while (!finished) {
    int pass = control.passIndex;
    if (pass >= 0 && size_t(pass) < scene->passes.size())
      bar.updatePass(scene->passes[size_t(pass)]->name, control.passDone, control.passTotal);
    else
      bar.update(control.pixelsDone, control.pixelsTotal, effectiveSpp);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  worker.join();
  bar.finish();
  g_control = nullptr;
  if (failure) std::rethrow_exception(failure);

  lancer::writeOutputs(*scene, *result, paths);
  const lancer::RayCounters& rays = result->rays;
  uint64_t total =
      rays.camera + rays.shadow + rays.reflection + rays.refraction + rays.transparency + rays.medium;
  std::fprintf(stderr, "lancer: %s: %dx%d, %d spp, %d threads, %.2f s, %srays/s, %llu NaN/Inf samples\n",
               paths.image.c_str(), scene->film.width, scene->film.height, result->spp, result->threads,
               result->seconds, lancer::formatRate(result->seconds > 0 ? total / result->seconds : 0).c_str(),
               static_cast<unsigned long long>(rays.nonFinite));
  return 0;
}

template <typename T>
std::vector<T> parseList(const std::string& text, const char* option) {
  std::vector<T> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (item.empty()) continue;
    try {
      size_t used = 0;
      T v;
      if constexpr (std::is_same_v<T, int>) v = std::stoi(item, &used);
      else v = std::stod(item, &used);
      if (used != item.size()) throw std::invalid_argument(item);
      out.push_back(v);
    } catch (const std::exception&) {
      throw lancer::Error(std::string(option) + ": expected a comma-separated list of numbers, got '" + text + "'");
    }
  }
  if (out.empty()) throw lancer::Error(std::string(option) + ": empty list");
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lancer: a plugin-based ray tracing engine on Embree"};
  app.require_subcommand(1);
  std::string scenePath;
  lancer::OutputPaths paths;
  int spp = 0, threads = 0, frame = 0;
  std::vector<std::string> overrides;
  // --frame N is --set frame=N (after the other --set, so it wins).
  std::vector<CLI::Option*> frameOptions;
  const char* frameHelp = "the frame to render (the scene's \"frame\"; same as --set frame=N)";

  auto* render = app.add_subcommand("render", "render a scene to an image");
  render->add_option("scene", scenePath, "scene file (JSON)")->required();
  render->add_option("-o,--output", paths.image, "output image: .exr (all channels) or .png/.jpg")->required();
  render->add_option("--preview", paths.preview, "also write a display preview (.png/.jpg)");
  render->add_option("--report", paths.report, "report path (default: OUTPUT with .report.json)");
  render->add_option("--spp", spp, "samples per pixel (overrides film.spp)")->check(CLI::PositiveNumber);
  render->add_option("--threads", threads, "worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
  render->add_option("--set", overrides, "override a scene value, e.g. film.width=256");
  frameOptions.push_back(render->add_option("--frame", frame, frameHelp)->check(CLI::NonNegativeNumber));

  auto* info = app.add_subcommand("info", "print the scene analysis and report without rendering");
  info->add_option("scene", scenePath, "scene file (JSON)")->required();
  info->add_option("--set", overrides, "override a scene value, e.g. film.width=256");
  frameOptions.push_back(info->add_option("--frame", frame, frameHelp)->check(CLI::NonNegativeNumber));

  auto* bench = app.add_subcommand("bench", "benchmarks");
  bench->require_subcommand(1);
  auto* accuracy = bench->add_subcommand("accuracy", "error against time over spp, max_depth, min_contribution and integrator");
  lancer::AccuracySweep sweep;
  std::string sppList = "1,4,16,64", depthList = "2,3,5,8", mcList = "0,0.01,0.1", integratorList = "whitted,path";
  accuracy->add_option("scene", scenePath, "scene file (JSON)")->required();
  accuracy->add_option("--out", sweep.outDir, "output folder (CSV, markdown, PNG, cache/)");
  accuracy->add_option("--spp", sppList, "samples per pixel to sweep (comma-separated)");
  accuracy->add_option("--max-depth", depthList, "max_depth values to sweep");
  accuracy->add_option("--min-contribution", mcList, "min_contribution values to sweep");
  accuracy->add_option("--integrators", integratorList, "integrators to sweep");
  accuracy->add_option("--reference-spp", sweep.referenceSpp, "spp of the converged reference (path)")->check(CLI::PositiveNumber);
  accuracy->add_option("--reference-max-depth", sweep.referenceMaxDepth, "max_depth of the reference")->check(CLI::PositiveNumber);
  accuracy->add_option("--scale", sweep.scale, "film resolution factor")->check(CLI::PositiveNumber);
  accuracy->add_option("--threads", sweep.threads, "worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
  accuracy->add_option("--set", sweep.overrides, "override a scene value, e.g. film.width=256");
  frameOptions.push_back(accuracy->add_option("--frame", frame, frameHelp)->check(CLI::NonNegativeNumber));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  for (CLI::Option* option : frameOptions)
    if (option->count()) {
      overrides.push_back("frame=" + std::to_string(frame));
      sweep.overrides.push_back("frame=" + std::to_string(frame));
    }

  struct sigaction action {};
  action.sa_handler = onInterrupt;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  try {
    if (*render) return renderCommand(scenePath, paths, spp, threads, overrides);
    if (*bench) {
      sweep.spp = parseList<int>(sppList, "--spp");
      sweep.maxDepth = parseList<int>(depthList, "--max-depth");
      sweep.minContribution = parseList<double>(mcList, "--min-contribution");
      sweep.integrators.clear();
      std::stringstream in(integratorList);
      for (std::string item; std::getline(in, item, ',');)
        if (!item.empty()) sweep.integrators.push_back(item);
      for (int v : sweep.spp)
        if (v < 1) throw lancer::Error("--spp: expected positive numbers");
      for (int v : sweep.maxDepth)
        if (v < 1) throw lancer::Error("--max-depth: expected positive numbers");
      auto result = lancer::runAccuracySweep(scenePath, sweep, [](const std::string& line) {
        std::fprintf(stderr, "lancer: %s\n", line.c_str());
      });
      std::printf("%s\n%s\n%s\n", result.csvPath.c_str(), result.markdownPath.c_str(), result.plotPath.c_str());
      return 0;
    }
    auto scene = lancer::loadSceneFile(scenePath, overrides);
    std::cout << lancer::sceneReport(*scene).dump(2) << std::endl;
    return 0;
  } catch (const lancer::Cancelled&) {
    std::fprintf(stderr, "lancer: interrupted; no output written\n");
    return 130;
  } catch (const lancer::Error& e) {
    std::fprintf(stderr, "lancer: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lancer: internal error: %s\n", e.what());
    return 1;
  }
}
