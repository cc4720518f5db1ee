// Accuracy against time: `lancer bench accuracy SCENE` and lancer.bench_accuracy().
//
// Renders a scene at every combination of the swept settings (integrator, spp, max_depth,
// min_contribution), measures each image's error against a converged reference (the
// path integrator at many spp, computed once and cached by the hash of the scene and the
// reference settings), and writes:
//   OUT/accuracy.csv   one row per setting: render seconds, RMSE, relative RMSE, ...
//   OUT/accuracy.md    the same as a markdown table, sorted by time, Pareto points marked
//   OUT/accuracy.png   relative RMSE against render time, log-log, Pareto front drawn
// The error ("relative RMSE") is the square root of relMSE, the mean over pixels and channels
// of (x - r)^2 / (r^2 + 0.01) (Rousselle et al. 2011), so that a few very bright pixels (a
// lamp seen directly) do not hide the error everywhere else; the absolute RMSE is reported
// too. The reference's own noise (its variance AOV) is removed from both. The render time is
// the render loop's wall-clock time (loading excluded). A setting is on the Pareto front
// when no other setting is both faster and more accurate.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace lancer {

struct AccuracySweep {
  std::vector<std::string> integrators{"whitted", "path"};
  std::vector<int> spp{1, 4, 16, 64};
  std::vector<int> maxDepth{2, 3, 5, 8};
  std::vector<double> minContribution{0.0, 0.01, 0.1};
  int referenceSpp = 1024;
  int referenceMaxDepth = 16;
  double scale = 1.0;  // film resolution factor (applied to every render and the reference)
  int threads = 0;
  std::string outDir = "out/accuracy";
  std::vector<std::string> overrides;  // --set KEY=VALUE, applied first
};

struct AccuracyRow {
  std::string integrator;
  int spp = 0, maxDepth = 0;
  double minContribution = 0;
  double seconds = 0;     // the render loop
  double rmse = 0;          // absolute, reference noise removed
  double relativeRmse = 0;  // sqrt(relMSE), reference noise removed
  double rmseOverMean = 0;  // rmse / mean of the reference
  double meanBias = 0;    // (mean of image - mean of reference) / mean of reference
  unsigned long long rays = 0;
  bool pareto = false;
};

struct AccuracyResult {
  std::vector<AccuracyRow> rows;
  std::string referencePath, csvPath, markdownPath, plotPath;
  bool referenceCached = false;
  double referenceSeconds = 0, referenceNoise = 0;
  int width = 0, height = 0;
};

// Runs the sweep on a scene file; log receives one line per render (may be null).
AccuracyResult runAccuracySweep(const std::string& scenePath, const AccuracySweep& sweep,
                                const std::function<void(const std::string&)>& log);

// Marks the rows on the Pareto front of (seconds, relativeRmse), both minimised; errors
// within 0.01% of each other count as equal.
void markPareto(std::vector<AccuracyRow>& rows);

}  // namespace lancer
