// lancer's command line:
//   lancer render SCENE -o OUT.exr [--preview OUT.png] [--spp N] [--threads N] [--frame N] [--set KEY=VALUE
//   ...] lancer info SCENE [--frame N] [--set KEY=VALUE ...] lancer bench accuracy SCENE [--out DIR] [--spp
//   1,4,16,64] [--max-depth 2,3,5,8]
//        [--min-contribution 0,0.01,0.1] [--integrators whitted,path] [--reference-spp N]
//        [--reference-max-depth N] [--scale F] [--threads N] [--set KEY=VALUE ...]
//   lancer batch SCENE --frames 0-7 --workers 2 -o DIR [--tiles 4x4] [--scheduler ADDRESS] [--set ...]
//        (python -m lancer.batch: frames or tiles on Dask, docs/batch.md)
// Exit codes: 0 success (and --help), 1 error (one line on stderr, command-line errors
// included), 128 + N when `render` is stopped by signal N: 130 SIGINT, 143 SIGTERM,
// 129 SIGHUP (no output file is left).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <thread>
#include <type_traits>

#include "core/bench/accuracy.h"
#include "core/cli/progress.h"
#include "core/cli/python_forward.h"
#include "core/error.h"
#include "core/loader/scene_loader.h"
#include "core/plugin/memory_budget.h"
#include "core/render/output.h"
#include "core/render/renderer.h"
#include "core/render/report.h"

namespace {

lancer::RenderControl* g_control = nullptr;
// The signal that stopped the render (0: none). Only an atomic store happens in the handler.
std::atomic<int> g_signal{0};

void onSignal(int signal) {
  g_signal = signal;
  if (g_control) g_control->cancel = true;
}

// Removes what writeOutputs wrote when a signal came while it was writing: each file is
// renamed into place whole, so the only way to leave "no file" is to take them back.
void removeOutputs(const lancer::OutputPaths& paths) {
  std::error_code ignored;
  std::filesystem::remove(paths.image, ignored);
  if (!paths.preview.empty()) std::filesystem::remove(paths.preview, ignored);
  std::filesystem::remove(paths.report.empty() ? lancer::defaultReportPath(paths.image) : paths.report,
                          ignored);
}

int renderCommand(const std::string& scenePath, const lancer::OutputPaths& paths, int spp, int threads,
                  const std::vector<std::string>& overrides, uint64_t maxMemory) {
  auto scene = lancer::loadSceneFile(scenePath, overrides, maxMemory);
  lancer::checkOutputPaths(paths);  // before the render, not after it
  if (g_signal) throw lancer::Cancelled();
  lancer::RenderControl control;
  g_control = &control;
  if (g_signal) control.cancel = true;  // came between the test above and this line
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

  if (g_signal) throw lancer::Cancelled();  // came after the last tile
  lancer::writeOutputs(*scene, *result, paths);
  if (g_signal) {
    removeOutputs(paths);
    throw lancer::Cancelled();
  }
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
      if constexpr (std::is_same_v<T, int>)
        v = std::stoi(item, &used);
      else
        v = std::stod(item, &used);
      if (used != item.size()) throw std::invalid_argument(item);
      out.push_back(v);
    } catch (const std::exception&) {
      throw lancer::Error(std::string(option) + ": expected a comma-separated list of numbers, got '" + text +
                          "'");
    }
  }
  if (out.empty()) throw lancer::Error(std::string(option) + ": empty list");
  return out;
}

// Integer options: CLI11's own range checks print the range as 0.000000 to 1.797e308 in
// full, and its conversion error does not say what was expected. This validator parses
// the text itself (as long long, so 10^10 and -1 are compared, not wrapped) and gives
// "expected ..., got 'TEXT'".
CLI::Validator integerIn(long long lo, long long hi, const std::string& expected) {
  return CLI::Validator(
      [lo, hi, expected](std::string& text) -> std::string {
        errno = 0;
        char* end = nullptr;
        long long v = std::strtoll(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0' || errno == ERANGE || v < lo || v > hi)
          return "expected " + expected + ", got '" + text + "'";
        return "";
      },
      "");  // no description: CLI11 would print the option's type as INT:INT
}

// Floating-point options (--scale), with the same form of message.
CLI::Validator positiveNumber() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || v <= 0)
          return "expected a positive number, got '" + text + "'";
        return "";
      },
      "");
}

// CLI11's messages become lancer's one-line form: "lancer: --spp: expected ..., got '0'".
std::string parseErrorLine(const CLI::ParseError& e) {
  std::string text = e.what();
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  // Subcommands in Python: everything after the name goes to the module.
  if (argc >= 2)
    if (const char* module = lancer::pythonSubcommandModule(argv[1]))
      return lancer::runPythonModule(module, argc - 2, argv + 2);
  CLI::App app{"lancer: a plugin-based ray tracing engine on Embree"};
  app.require_subcommand(1);
  std::string scenePath;
  lancer::OutputPaths paths;
  int spp = 0, threads = 0, frame = 0;
  uint64_t maxMemory = 0;  // 0: 80% of MemTotal
  std::string maxMemoryText;
  const CLI::Validator positive = integerIn(1, INT_MAX, "a positive integer");
  const CLI::Validator nonNegative = integerIn(0, INT_MAX, "a non-negative integer");
  const CLI::Validator threadCount =
      integerIn(0, lancer::kMaxThreads, "0 (every core) to " + std::to_string(lancer::kMaxThreads));
  const char* maxMemoryHelp = "memory the scene may take, e.g. 8G (K, M, G, T; default 80% of MemTotal)";
  std::vector<std::string> overrides;
  // --frame N is --set frame=N (after the other --set, so it wins).
  std::vector<CLI::Option*> frameOptions;
  const char* frameHelp = "the frame to render (the scene's \"frame\"; same as --set frame=N)";

  auto* render = app.add_subcommand("render", "render a scene to an image");
  render->add_option("scene", scenePath, "scene file (JSON)")->required();
  render->add_option("-o,--output", paths.image, "output image: .exr (all channels) or .png/.jpg")
      ->required();
  render->add_option("--preview", paths.preview, "also write a display preview (.png/.jpg)");
  render->add_option("--report", paths.report, "report path (default: OUTPUT with .report.json)");
  render->add_option("--spp", spp, "samples per pixel (overrides film.spp)")->check(positive);
  render->add_option("--threads", threads, "worker threads (default: all cores)")->check(threadCount);
  render->add_option("--max-memory", maxMemoryText, maxMemoryHelp);
  render->add_option("--set", overrides, "override a scene value, e.g. film.width=256");
  frameOptions.push_back(render->add_option("--frame", frame, frameHelp)->check(nonNegative));

  // Listed for --help only: main() hands `batch` to Python before parsing.
  app.add_subcommand("batch", "render frames or tiles on Dask (lancer batch --help; docs/batch.md)");
  auto* info = app.add_subcommand("info", "print the scene analysis and report without rendering");
  info->add_option("scene", scenePath, "scene file (JSON)")->required();
  info->add_option("--set", overrides, "override a scene value, e.g. film.width=256");
  info->add_option("--max-memory", maxMemoryText, maxMemoryHelp);
  frameOptions.push_back(info->add_option("--frame", frame, frameHelp)->check(nonNegative));

  auto* bench = app.add_subcommand("bench", "benchmarks");
  bench->require_subcommand(1);
  auto* accuracy = bench->add_subcommand(
      "accuracy", "error against time over spp, max_depth, min_contribution and integrator");
  lancer::AccuracySweep sweep;
  std::string sppList = "1,4,16,64", depthList = "2,3,5,8", mcList = "0,0.01,0.1",
              integratorList = "whitted,path";
  accuracy->add_option("scene", scenePath, "scene file (JSON)")->required();
  accuracy->add_option("--out", sweep.outDir, "output folder (CSV, markdown, PNG, cache/)");
  accuracy->add_option("--spp", sppList, "samples per pixel to sweep (comma-separated)");
  accuracy->add_option("--max-depth", depthList, "max_depth values to sweep");
  accuracy->add_option("--min-contribution", mcList, "min_contribution values to sweep");
  accuracy->add_option("--integrators", integratorList, "integrators to sweep");
  accuracy->add_option("--reference-spp", sweep.referenceSpp, "spp of the converged reference (path)")
      ->check(positive);
  accuracy->add_option("--reference-max-depth", sweep.referenceMaxDepth, "max_depth of the reference")
      ->check(positive);
  accuracy->add_option("--scale", sweep.scale, "film resolution factor")->check(positiveNumber());
  accuracy->add_option("--threads", sweep.threads, "worker threads (default: all cores)")->check(threadCount);
  accuracy->add_option("--set", sweep.overrides, "override a scene value, e.g. film.width=256");
  frameOptions.push_back(accuracy->add_option("--frame", frame, frameHelp)->check(nonNegative));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::fprintf(stderr, "lancer: %s\n", parseErrorLine(e).c_str());
    return 1;
  }
  if (!maxMemoryText.empty()) {
    try {
      maxMemory = lancer::parseMemorySize(maxMemoryText);
    } catch (const lancer::Error& e) {
      std::fprintf(stderr, "lancer: --max-memory: %s\n", e.what());
      return 1;
    }
  }

  for (CLI::Option* option : frameOptions)
    if (option->count()) {
      overrides.push_back("frame=" + std::to_string(frame));
      sweep.overrides.push_back("frame=" + std::to_string(frame));
    }

  // Only `render` catches the signals: it stops its tiles or pass and cleans up. `info`
  // writes nothing and `bench` does not poll a cancel flag, so both keep the default
  // action (ended by the signal, which the shell reports as 128 + N as well).
  if (*render) {
    struct sigaction action {};
    action.sa_handler = onSignal;
    sigemptyset(&action.sa_mask);
    for (int signal : {SIGINT, SIGTERM, SIGHUP}) sigaction(signal, &action, nullptr);
  }

  try {
    if (*render) return renderCommand(scenePath, paths, spp, threads, overrides, maxMemory);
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
      std::printf("%s\n%s\n%s\n", result.csvPath.c_str(), result.markdownPath.c_str(),
                  result.plotPath.c_str());
      return 0;
    }
    auto scene = lancer::loadSceneFile(scenePath, overrides, maxMemory);
    std::cout << lancer::sceneReport(*scene).dump(2) << std::endl;
    return 0;
  } catch (const lancer::Cancelled&) {
    int signal = g_signal ? g_signal.load() : SIGINT;
    if (signal == SIGINT)
      std::fprintf(stderr, "lancer: interrupted; no output written\n");
    else
      std::fprintf(stderr, "lancer: interrupted by %s; no output written\n",
                   signal == SIGTERM ? "SIGTERM" : "SIGHUP");
    return 128 + signal;
  } catch (const lancer::Error& e) {
    std::fprintf(stderr, "lancer: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lancer: internal error: %s\n", e.what());
    return 1;
  }
}
