#include "core/bench/accuracy.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/image/image_io.h"
#include "core/integrators/integrator.h"
#include "core/loader/scene_loader.h"
#include "core/render/renderer.h"

namespace lancer {

namespace fs = std::filesystem;

namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

struct Rendered {
  std::vector<float> rgb;  // w * h * 3
  std::vector<float> variance;
  double seconds = 0;
  unsigned long long rays = 0;
  int width = 0, height = 0;
};

Rendered renderWith(const std::string& scenePath, const std::vector<std::string>& overrides, int spp, int threads,
                    bool variance) {
  auto scene = loadSceneFile(scenePath, overrides);
  RenderControl control;
  RenderResult result = render(*scene, RenderOptions{spp, threads}, control);
  std::vector<std::string> aovs;
  if (variance) aovs.push_back("variance");
  ImageChannels image = result.film.resolve(result.spp, aovs);
  Rendered out;
  out.width = image.width;
  out.height = image.height;
  size_t nc = image.channelNames.size(), n = size_t(image.width) * image.height;
  out.rgb.resize(n * 3);
  if (variance) out.variance.resize(n * 3);
  for (size_t p = 0; p < n; ++p)
    for (int c = 0; c < 3; ++c) {
      out.rgb[p * 3 + c] = image.pixels[p * nc + c];
      if (variance) out.variance[p * 3 + c] = image.pixels[p * nc + 4 + c];
    }
  out.seconds = result.seconds;
  const RayCounters& r = result.rays;
  out.rays = r.camera + r.shadow + r.reflection + r.refraction + r.transparency + r.medium;
  if (r.nonFinite) throw Error(scenePath + ": " + std::to_string(r.nonFinite) + " NaN/Inf samples in a sweep render");
  return out;
}

// --- the plot ------------------------------------------------------------------------
class Plot {
 public:
  Plot(int w, int h) : w_(w), h_(h), buf_(OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::FLOAT)) {
    float white[3] = {1, 1, 1};
    OIIO::ImageBufAlgo::fill(buf_, white);
    for (const char* f : {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                          "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
                          "/usr/share/fonts/truetype/freefont/FreeSans.ttf"})
      if (fs::exists(f)) {
        font_ = f;
        break;
      }
  }
  void line(double x0, double y0, double x1, double y1, const float* c, int width = 1) {
    for (int k = 0; k < width; ++k) {
      double o = k - (width - 1) / 2.0;
      bool steep = std::abs(y1 - y0) > std::abs(x1 - x0);
      double ox = steep ? o : 0, oy = steep ? 0 : o;
      OIIO::ImageBufAlgo::render_line(buf_, int(std::lround(x0 + ox)), int(std::lround(y0 + oy)),
                                      int(std::lround(x1 + ox)), int(std::lround(y1 + oy)), {c, 3});
    }
  }
  void disc(double cx, double cy, double r, const float* fill, const float* edge) {
    for (int y = int(cy - r - 1); y <= int(cy + r + 1); ++y)
      for (int x = int(cx - r - 1); x <= int(cx + r + 1); ++x) {
        if (x < 0 || y < 0 || x >= w_ || y >= h_) continue;
        double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
        if (d <= r) buf_.setpixel(x, y, d > r - 1.5 && edge ? edge : fill, 3);
      }
  }
  void square(double cx, double cy, double r, const float* fill, const float* edge) {
    for (int y = int(cy - r); y <= int(cy + r); ++y)
      for (int x = int(cx - r); x <= int(cx + r); ++x) {
        if (x < 0 || y < 0 || x >= w_ || y >= h_) continue;
        bool border = std::abs(x + 0.5 - cx) > r - 1.5 || std::abs(y + 0.5 - cy) > r - 1.5;
        buf_.setpixel(x, y, border && edge ? edge : fill, 3);
      }
  }
  void text(int x, int y, const std::string& s, int size, const float* c, OIIO::ImageBufAlgo::TextAlignX ax =
                                                                               OIIO::ImageBufAlgo::TextAlignX::Left) {
    if (font_.empty()) return;
    OIIO::ImageBufAlgo::render_text(buf_, x, y, s, size, font_, {c, 3}, ax);
  }
  void write(const std::string& path) {
    ImageChannels image;
    image.width = w_;
    image.height = h_;
    image.channelNames = {"R", "G", "B"};
    image.pixels.resize(size_t(w_) * h_ * 3);
    buf_.get_pixels(OIIO::ROI(0, w_, 0, h_, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, image.pixels.data());
    writePreview(image, path, "raw");  // the colours are display values already
  }
  bool hasFont() const { return !font_.empty(); }

 private:
  int w_, h_;
  OIIO::ImageBuf buf_;
  std::string font_;
};

void plotRows(const std::vector<AccuracyRow>& rows, const std::string& title, const std::string& path) {
  const int W = 960, H = 660, left = 90, right = 190, top = 70, bottom = 70;
  Plot plot(W, H);
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  auto yOf = [](const AccuracyRow& r) { return std::max(r.relativeRmse, 1e-5); };
  for (const auto& r : rows) {
    xmin = std::min(xmin, r.seconds), xmax = std::max(xmax, r.seconds);
    ymin = std::min(ymin, yOf(r)), ymax = std::max(ymax, yOf(r));
  }
  double lx0 = std::floor(std::log10(std::max(xmin, 1e-4))), lx1 = std::ceil(std::log10(std::max(xmax, 1e-3)));
  double ly0 = std::floor(std::log10(ymin)), ly1 = std::ceil(std::log10(ymax));
  if (lx1 <= lx0) lx1 = lx0 + 1;
  if (ly1 <= ly0) ly1 = ly0 + 1;
  auto px = [&](double s) { return left + (std::log10(std::max(s, 1e-6)) - lx0) / (lx1 - lx0) * (W - left - right); };
  auto py = [&](double e) { return H - bottom - (std::log10(std::max(e, 1e-6)) - ly0) / (ly1 - ly0) * (H - top - bottom); };
  const float grid[3] = {0.88f, 0.88f, 0.88f}, minor[3] = {0.95f, 0.95f, 0.95f}, black[3] = {0, 0, 0},
              grey[3] = {0.35f, 0.35f, 0.35f};
  const float colour[2][3] = {{0.90f, 0.45f, 0.05f}, {0.10f, 0.35f, 0.80f}};  // whitted, path
  for (double d = lx0; d < lx1; ++d)
    for (int k = 2; k < 10; ++k) plot.line(px(k * std::pow(10, d)), top, px(k * std::pow(10, d)), H - bottom, minor);
  for (double d = ly0; d < ly1; ++d)
    for (int k = 2; k < 10; ++k) plot.line(left, py(k * std::pow(10, d)), W - right, py(k * std::pow(10, d)), minor);
  for (double d = lx0; d <= lx1; ++d) {
    plot.line(px(std::pow(10, d)), top, px(std::pow(10, d)), H - bottom, grid);
    plot.text(int(px(std::pow(10, d))), H - bottom + 22, number(std::pow(10, d)), 15, black,
              OIIO::ImageBufAlgo::TextAlignX::Center);
  }
  for (double d = ly0; d <= ly1; ++d) {
    plot.line(left, py(std::pow(10, d)), W - right, py(std::pow(10, d)), grid);
    plot.text(left - 8, int(py(std::pow(10, d))) + 5, number(std::pow(10, d)), 15, black,
              OIIO::ImageBufAlgo::TextAlignX::Right);
  }
  plot.line(left, H - bottom, W - right, H - bottom, black, 2);
  plot.line(left, top, left, H - bottom, black, 2);
  plot.text((left + W - right) / 2, H - 22, "render time (s)", 17, black, OIIO::ImageBufAlgo::TextAlignX::Center);
  plot.text(12, top - 14, "relative RMSE (sqrt relMSE) vs converged reference", 16, black);
  plot.text(12, 24, title, 17, black);

  // The Pareto front, as a staircase through its points in time order.
  std::vector<const AccuracyRow*> front;
  for (const auto& r : rows)
    if (r.pareto) front.push_back(&r);
  std::sort(front.begin(), front.end(), [](auto* a, auto* b) { return a->seconds < b->seconds; });
  for (size_t i = 0; i + 1 < front.size(); ++i) {
    plot.line(px(front[i]->seconds), py(yOf(*front[i])), px(front[i + 1]->seconds), py(yOf(*front[i])), black, 2);
    plot.line(px(front[i + 1]->seconds), py(yOf(*front[i])), px(front[i + 1]->seconds), py(yOf(*front[i + 1])), black, 2);
  }
  for (const auto& r : rows) {
    int k = r.integrator == "path" ? 1 : 0;
    double radius = 3 + 1.2 * std::log2(double(std::max(1, r.spp)));  // marker size grows with spp
    if (k == 1) plot.disc(px(r.seconds), py(yOf(r)), radius, colour[k], r.pareto ? black : nullptr);
    else plot.square(px(r.seconds), py(yOf(r)), radius * 0.85, colour[k], r.pareto ? black : nullptr);
  }
  // Legend.
  int lx = W - right + 18, ly = top + 10;
  plot.square(lx + 6, ly, 6, colour[0], nullptr);
  plot.text(lx + 20, ly + 5, "whitted", 15, black);
  plot.disc(lx + 6, ly + 26, 7, colour[1], nullptr);
  plot.text(lx + 20, ly + 31, "path", 15, black);
  plot.line(lx, ly + 52, lx + 14, ly + 52, black, 2);
  plot.text(lx + 20, ly + 57, "Pareto front", 15, black);
  plot.disc(lx + 6, ly + 80, 6, grid, black);
  plot.text(lx + 20, ly + 85, "on the front", 15, black);
  plot.text(lx, ly + 115, "marker size: spp", 13, grey);
  plot.text(lx, ly + 133, "(1, 4, 16, 64 ...)", 13, grey);
  // Label the front's points with their settings.
  for (const AccuracyRow* r : front) {
    std::string label = (r->integrator == "path" ? "P " : "W ") + std::to_string(r->spp) + "spp d" +
                        std::to_string(r->maxDepth) + " mc" + number(r->minContribution);
    plot.text(int(px(r->seconds)) + 8, int(py(yOf(*r))) - 8, label, 11, grey);
  }
  plot.write(path);
}

}  // namespace

void markPareto(std::vector<AccuracyRow>& rows) {
  // Errors within 0.01% of each other count as equal (settings that render the same image
  // up to a handful of pixels): the faster one dominates.
  auto noWorse = [](double a, double b) { return a <= b * (1 + 1e-4); };
  for (auto& r : rows) {
    r.pareto = true;
    for (const auto& o : rows)
      if (&o != &r && o.seconds <= r.seconds && noWorse(o.relativeRmse, r.relativeRmse) &&
          (o.seconds < r.seconds || o.relativeRmse < r.relativeRmse)) {
        r.pareto = false;
        break;
      }
  }
}

AccuracyResult runAccuracySweep(const std::string& scenePath, const AccuracySweep& sweep,
                                const std::function<void(const std::string&)>& log) {
  auto say = [&](const std::string& s) {
    if (log) log(s);
  };
  AccuracyResult result;
  std::vector<std::string> base = sweep.overrides;
  {
    auto probe = loadSceneFile(scenePath, base);
    int w = std::max(1, int(std::lround(probe->film.width * sweep.scale)));
    int h = std::max(1, int(std::lround(probe->film.height * sweep.scale)));
    if (sweep.scale != 1.0) {
      if (probe->film.hasCrop) throw Error(scenePath + ": film.crop: a sweep with --scale needs a scene without a crop");
      base.push_back("film.width=" + std::to_string(w));
      base.push_back("film.height=" + std::to_string(h));
    }
    result.width = w;
    result.height = h;
  }
  fs::path out(sweep.outDir);
  fs::create_directories(out / "cache");

  // The reference: path, many spp, another seed, with its variance AOV; cached.
  std::vector<std::string> refOverrides = base;
  refOverrides.insert(refOverrides.end(),
                      {"integrator.type=path", "integrator.max_depth=" + std::to_string(sweep.referenceMaxDepth),
                       "integrator.min_contribution=0", "film.seed=1", "film.spp=" + std::to_string(sweep.referenceSpp),
                       "film.aovs=[\"variance\"]"});
  std::string hash = loadSceneFile(scenePath, refOverrides)->hash;
  fs::path refPath = out / "cache" / ("reference-" + hash + ".exr");
  result.referencePath = refPath.string();
  std::vector<float> ref, refVar;
  if (fs::exists(refPath)) {
    ImageChannels image = readImage(refPath.string());
    size_t nc = image.channelNames.size(), n = size_t(image.width) * image.height;
    auto index = [&](const std::string& name) {
      auto it = std::find(image.channelNames.begin(), image.channelNames.end(), name);
      if (it == image.channelNames.end()) throw Error(refPath.string() + ": no channel " + name);
      return size_t(it - image.channelNames.begin());
    };
    size_t ci[3] = {index("R"), index("G"), index("B")}, vi[3] = {index("variance.R"), index("variance.G"), index("variance.B")};
    ref.resize(n * 3), refVar.resize(n * 3);
    for (size_t p = 0; p < n; ++p)
      for (int c = 0; c < 3; ++c) ref[p * 3 + c] = image.pixels[p * nc + ci[c]], refVar[p * 3 + c] = image.pixels[p * nc + vi[c]];
    result.referenceCached = true;
    say("reference: " + refPath.string() + " (cached)");
  } else {
    say("reference: path, " + std::to_string(sweep.referenceSpp) + " spp, max_depth " +
        std::to_string(sweep.referenceMaxDepth) + " ...");
    Rendered r = renderWith(scenePath, refOverrides, sweep.referenceSpp, sweep.threads, true);
    ref = r.rgb;
    refVar = r.variance;
    result.referenceSeconds = r.seconds;
    ImageChannels image;
    image.width = r.width;
    image.height = r.height;
    image.channelNames = {"R", "G", "B", "variance.R", "variance.G", "variance.B"};
    size_t n = size_t(r.width) * r.height;
    image.pixels.resize(n * 6);
    for (size_t p = 0; p < n; ++p)
      for (int c = 0; c < 3; ++c) image.pixels[p * 6 + c] = ref[p * 3 + c], image.pixels[p * 6 + 3 + c] = refVar[p * 3 + c];
    image.attributes = {{"lancer:reference_spp", sweep.referenceSpp}, {"lancer:scene_hash", hash}};
    writeExr(image, refPath.string());
    say("reference: " + number(r.seconds) + " s, written to " + refPath.string());
  }
  double refMean = 0, noise = 0;
  for (size_t i = 0; i < ref.size(); ++i) refMean += ref[i], noise += refVar[i];
  refMean /= double(ref.size());
  noise /= double(ref.size());
  result.referenceNoise = std::sqrt(noise);
  if (!(refMean > 0)) throw Error(scenePath + ": the reference image is black; nothing to measure against");

  for (const std::string& integrator : sweep.integrators)
    for (int depth : sweep.maxDepth)
      for (double mc : sweep.minContribution)
        for (int spp : sweep.spp) {
          std::vector<std::string> o = base;
          o.insert(o.end(), {"integrator.type=" + integrator, "integrator.max_depth=" + std::to_string(depth),
                             "integrator.min_contribution=" + number(mc), "film.seed=0", "film.aovs=[]"});
          Rendered r = renderWith(scenePath, o, spp, sweep.threads, false);
          if (r.rgb.size() != ref.size()) throw Error("internal: sweep and reference sizes differ");
          double mse = 0, rel = 0, relNoise = 0, mean = 0;
          for (size_t i = 0; i < ref.size(); ++i) {
            double d = double(r.rgb[i]) - ref[i], w = 1 / (double(ref[i]) * ref[i] + 0.01);
            mse += d * d;
            rel += d * d * w;
            relNoise += refVar[i] * w;
            mean += r.rgb[i];
          }
          mse = mse / double(ref.size()) - noise;
          rel = (rel - relNoise) / double(ref.size());
          mean /= double(ref.size());
          AccuracyRow row;
          row.integrator = integrator;
          row.spp = spp;
          row.maxDepth = depth;
          row.minContribution = mc;
          row.seconds = r.seconds;
          row.rmse = std::sqrt(std::max(0.0, mse));
          row.relativeRmse = std::sqrt(std::max(0.0, rel));
          row.rmseOverMean = row.rmse / refMean;
          row.meanBias = mean / refMean - 1;
          row.rays = r.rays;
          result.rows.push_back(row);
          say(integrator + " spp " + std::to_string(spp) + " max_depth " + std::to_string(depth) +
              " min_contribution " + number(mc) + ": " + number(r.seconds) + " s, relative RMSE " + number(row.relativeRmse));
        }
  markPareto(result.rows);
  std::sort(result.rows.begin(), result.rows.end(), [](const AccuracyRow& a, const AccuracyRow& b) { return a.seconds < b.seconds; });

  result.csvPath = (out / "accuracy.csv").string();
  {
    std::ofstream csv(result.csvPath);
    csv << "integrator,spp,max_depth,min_contribution,seconds,rmse,rmse_over_mean,relative_rmse,mean_bias,rays,pareto\n";
    for (const auto& r : result.rows)
      csv << r.integrator << ',' << r.spp << ',' << r.maxDepth << ',' << number(r.minContribution) << ','
          << number(r.seconds) << ',' << number(r.rmse) << ',' << number(r.rmseOverMean) << ','
          << number(r.relativeRmse) << ',' << number(r.meanBias)
          << ',' << r.rays << ',' << (r.pareto ? 1 : 0) << '\n';
    if (!csv) throw Error(result.csvPath + ": cannot write");
  }
  std::string name = fs::path(scenePath).filename().string();
  result.markdownPath = (out / "accuracy.md").string();
  {
    std::ofstream md(result.markdownPath);
    md << "# Accuracy against time: " << name << "\n\n"
       << result.width << " x " << result.height << " pixels; reference: path, " << sweep.referenceSpp << " spp, max_depth "
       << sweep.referenceMaxDepth << " (its own noise, RMSE " << number(result.referenceNoise)
       << ", is removed from each error). RMSE / mean: the absolute RMSE over the reference's mean (" << number(refMean)
       << "), relative RMSE = sqrt(mean of (x - r)^2 / (r^2 + 0.01)) over pixels and channels (relMSE); "
          "bias = relative difference of the image means. Sorted by render time; **P** marks the Pareto front of "
          "(time, relative RMSE): no other setting is both faster and more accurate.\n\n"
       << "| integrator | spp | max_depth | min_contribution | seconds | relative RMSE | RMSE / mean | bias | rays | Pareto |\n"
       << "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | :---: |\n";
    char buf[256];
    for (const auto& r : result.rows) {
      std::snprintf(buf, sizeof buf, "| %s | %d | %d | %g | %.4f | %.4f | %.4f | %+.2f%% | %llu | %s |\n",
                    r.integrator.c_str(), r.spp, r.maxDepth, r.minContribution, r.seconds, r.relativeRmse,
                    r.rmseOverMean, 100 * r.meanBias, r.rays, r.pareto ? "**P**" : "");
      md << buf;
    }
    if (!md) throw Error(result.markdownPath + ": cannot write");
  }
  result.plotPath = (out / "accuracy.png").string();
  plotRows(result.rows,
           name + ": " + std::to_string(result.width) + "x" + std::to_string(result.height) + ", reference path " +
               std::to_string(sweep.referenceSpp) + " spp, max_depth " + std::to_string(sweep.referenceMaxDepth),
           result.plotPath);
  say("wrote " + result.csvPath + ", " + result.markdownPath + ", " + result.plotPath);
  return result;
}

}  // namespace lancer
