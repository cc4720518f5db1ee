// The film's samplers (core/sampling/): the Sobol (0, 2)-sequence and its Owen scrambling,
// the net each zsobol pixel receives, the strata of "stratified", the error slopes on smooth
// integrands, the independence of dimensions, and images that do not depend on the threads.
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <set>
#include <vector>

#include "core/render/renderer.h"
#include "core/sampling/sample_stream.h"
#include "core/sampling/sobol.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

std::unique_ptr<Sampler> makeSampler(const char* name, int width, int height, int spp, uint64_t seed = 0) {
  std::unique_ptr<Sampler> s = test::build<Sampler>(TypeCategory::Sampler, Json::object({{"type", name}}));
  s->prepare(width, height, spp, seed);
  return s;
}

// Whether n points of [0, 1)^2 (n = 2^m) put exactly one point in every elementary interval
// of area 1/n: the (0, m, 2)-net property.
bool isZeroNet(const std::vector<Vec2f>& points) {
  const int n = int(points.size());
  int m = 0;
  while ((1 << m) < n) ++m;
  for (int a = 0; a <= m; ++a) {
    int cols = 1 << a, rows = 1 << (m - a);
    std::vector<int> count(size_t(n), 0);
    for (const Vec2f& p : points) ++count[size_t(int(p.y * float(rows)) * cols + int(p.x * float(cols)))];
    for (int c : count)
      if (c != 1) return false;
  }
  return true;
}

// The points of dimension pair `dimension` of the spp samples of pixel (x, y); the streams
// first draw `before` 1D values, as a path does before it reaches that pair.
std::vector<Vec2f> pixelPoints(const Sampler& s, int x, int y, int spp, int before) {
  std::vector<Vec2f> points;
  for (int i = 0; i < spp; ++i) {
    SampleStream stream = s.stream(x, y, uint32_t(i));
    for (int k = 0; k < before; ++k) stream.next1D();
    points.push_back(stream.next2D());
  }
  return points;
}

// RMSE over `pixels` pixels of the spp-sample estimate of the integral of f over the unit
// square (dimension pair 2 of each stream, after the pixel filter's pair).
double integrationRmse(const char* sampler, int spp, const std::function<double(Vec2f)>& f, double exact) {
  const int side = 16;
  auto s = makeSampler(sampler, side, side, spp, 7);
  double sum2 = 0;
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      double estimate = 0;
      for (int i = 0; i < spp; ++i) {
        SampleStream stream = s->stream(x, y, uint32_t(i));
        stream.next2D();
        estimate += f(stream.next2D());
      }
      estimate /= spp;
      sum2 += (estimate - exact) * (estimate - exact);
    }
  return std::sqrt(sum2 / (side * side));
}

// The least-squares slope of log(RMSE) against log(spp).
double errorSlope(const char* sampler, const std::function<double(Vec2f)>& f, double exact) {
  std::vector<double> lx, ly;
  for (int spp : {16, 64, 256, 1024}) {
    lx.push_back(std::log(double(spp)));
    ly.push_back(std::log(integrationRmse(sampler, spp, f, exact)));
  }
  double mx = 0, my = 0;
  for (size_t i = 0; i < lx.size(); ++i) mx += lx[i] / lx.size(), my += ly[i] / ly.size();
  double num = 0, den = 0;
  for (size_t i = 0; i < lx.size(); ++i)
    num += (lx[i] - mx) * (ly[i] - my), den += (lx[i] - mx) * (lx[i] - mx);
  return num / den;
}

}  // namespace

TEST_CASE("Sobol.FirstPointsFormZeroNets") {
  // Aligned blocks of 2^m indices of Sobol's first two dimensions are (0, m, 2)-nets, and an
  // Owen scramble keeps them so.
  for (int m = 1; m <= 10; ++m)
    for (uint32_t start : {0u, 1u << m, 5u << m}) {
      std::vector<Vec2f> plain, scrambled;
      for (uint32_t i = start; i < start + (1u << m); ++i) {
        uint32_t a = sobol::firstDimensionReversed(i), b = sobol::secondDimensionReversed(i);
        plain.push_back({sobol::toUnit(sobol::reverseBits(a)), sobol::toUnit(sobol::reverseBits(b))});
        scrambled.push_back({sobol::toUnit(sobol::owenScrambleReversed(a, 0x1234567u)),
                             sobol::toUnit(sobol::owenScrambleReversed(b, 0x89abcdefu))});
      }
      REQUIRE(isZeroNet(plain));
      REQUIRE(isZeroNet(scrambled));
    }
  // Dimension 1's first points, by hand: 1/2, 3/4 + ..., the columns 1/2, 3/4, 5/8, 15/16.
  REQUIRE(sobol::reverseBits(sobol::secondDimensionReversed(1)) == 0x80000000u);
  REQUIRE(sobol::reverseBits(sobol::secondDimensionReversed(2)) == 0xC0000000u);
  REQUIRE(sobol::reverseBits(sobol::secondDimensionReversed(4)) == 0xA0000000u);
  REQUIRE(sobol::reverseBits(sobol::secondDimensionReversed(8)) == 0xF0000000u);
  // Control: 64 independent points are not a net.
  std::vector<Vec2f> random;
  SampleStream stream(1, 2, 3);
  for (int i = 0; i < 64; ++i) random.push_back(stream.next2D());
  REQUIRE_FALSE(isZeroNet(random));
}

TEST_CASE("Sobol.ScrambleIsUniform") {
  // An Owen-scrambled point is uniform over the seeds: the first point (index 0, which is
  // 0 unscrambled) lands in each of 16 bins about equally often.
  std::vector<int> bins(16, 0);
  const int n = 16000;
  for (int k = 0; k < n; ++k) {
    uint32_t seed = uint32_t(mix64(uint64_t(k)));
    ++bins[size_t(sobol::toUnit(sobol::owenScrambleReversed(0, seed)) * 16)];
  }
  for (int c : bins) REQUIRE(std::abs(c - n / 16) < 5 * std::sqrt(n / 16.0));
}

TEST_CASE("ZSobol.EachPixelReceivesANet") {
  // Every pixel's samples, in every dimension pair, are a whole block of the scrambled
  // sequence: a (0, k, 2)-net for spp = 2^k, odd k included, whatever came before in the stream.
  for (int spp : {16, 32, 64, 256}) {
    auto s = makeSampler("zsobol", 40, 30, spp, 3);
    for (auto [x, y] : {std::pair{0, 0}, {17, 5}, {39, 29}})
      for (int before : {0, 1, 3, 8}) REQUIRE(isZeroNet(pixelPoints(*s, x, y, spp, before)));
  }
  // Films beyond the 32 bits of the sequence (16384 wide at 2^20 spp: Morton tiles of 64
  // pixels): the same place in two tiles draws other values (the tile reaches the seeds).
  auto big = makeSampler("zsobol", 16384, 2, 1 << 20, 0);
  for (uint32_t i : {0u, 1u, 77u}) {
    Vec2f a = big->stream(3, 1, i).next2D(), b = big->stream(3 + 64 * 78, 1, i).next2D();
    REQUIRE((a.x >= 0 && a.x < 1 && a.y >= 0 && a.y < 1));
    REQUIRE((a.x != b.x || a.y != b.y));
  }
  // Control: stratified's 64 samples fill the 8 x 8 cells but not the 64 x 1 columns.
  auto strat = makeSampler("stratified", 40, 30, 64, 3);
  REQUIRE_FALSE(isZeroNet(pixelPoints(*strat, 17, 5, 64, 0)));
}

TEST_CASE("ZSobol.NeighbouringPixelsDiffer") {
  // Neighbours draw different blocks (so that their errors do not repeat), and the same
  // arguments give the same values (determinism).
  auto s = makeSampler("zsobol", 8, 8, 16, 0);
  std::set<float> firsts;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) firsts.insert(s->stream(x, y, 0).next2D().x);
  REQUIRE(firsts.size() >= 60);
  SampleStream a = s->stream(3, 4, 5), b = s->stream(3, 4, 5);
  for (int k = 0; k < 20; ++k) REQUIRE(a.next1D() == b.next1D());
  // Another seed, other values.
  auto t = makeSampler("zsobol", 8, 8, 16, 1);
  REQUIRE(t->stream(3, 4, 5).next1D() != s->stream(3, 4, 5).next1D());
}

TEST_CASE("Stratified.OneSampleInEachStratum") {
  for (int spp : {1, 7, 16, 64, 100}) {
    auto s = makeSampler("stratified", 4, 4, spp, 2);
    // 1D: n strata, one sample each (after two other dimensions).
    std::vector<int> strata(size_t(spp), 0);
    for (int i = 0; i < spp; ++i) {
      SampleStream stream = s->stream(1, 2, uint32_t(i));
      stream.next2D();
      ++strata[size_t(stream.next1D() * float(spp))];
    }
    for (int c : strata) REQUIRE(c == 1);
    // 2D: a x b cells, a = ceil(sqrt(n)), b = ceil(n / a), each at most once.
    int a = int(std::ceil(std::sqrt(double(spp)))), b = (spp + a - 1) / a;
    std::vector<int> cells(size_t(a * b), 0);
    for (const Vec2f& p : pixelPoints(*s, 1, 2, spp, 1))
      ++cells[size_t(int(p.y * float(b)) * a + int(p.x * float(a)))];
    int filled = 0;
    for (int c : cells) {
      REQUIRE(c <= 1);
      filled += c;
    }
    REQUIRE(filled == spp);
  }
}

TEST_CASE("Stratified.EachSampleIsUniform") {
  // At spp 8 the pairs have 3 x 3 cells, one left empty in each pixel: over many pixels every
  // cell must still receive 8/9 of a sample a pixel (a permutation without its final rotation
  // left some cells empty 1.6 times as often as others).
  const int side = 160, spp = 8;
  auto s = makeSampler("stratified", side, side, spp, 9);
  std::vector<double> cells(9, 0), strata(size_t(spp), 0);
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x)
      for (int i = 0; i < spp; ++i) {
        SampleStream stream = s->stream(x, y, uint32_t(i));
        Vec2f u = stream.next2D();
        ++cells[size_t(int(u.y * 3) * 3 + int(u.x * 3))];
        ++strata[size_t(stream.next1D() * float(spp))];
      }
  const double expected = double(side) * side * spp / 9;
  for (double c : cells) REQUIRE(std::abs(c - expected) < 5 * std::sqrt(expected));
  for (double c : strata) REQUIRE(c == double(side) * side);  // 1D: every stratum, every pixel
}

TEST_CASE("Samplers.ErrorFallsFasterThanIndependent") {
  // A smooth integrand: f(x, y) = e^x sin(pi y / 2) (1 + y), integral (e - 1) (2/pi + 4/pi^2).
  auto f = [](Vec2f u) { return std::exp(double(u.x)) * std::sin(M_PI * u.y / 2) * (1 + u.y); };
  const double exact = (M_E - 1) * (2 / M_PI + 4 / (M_PI * M_PI));
  double independent = errorSlope("independent", f, exact);
  double stratified = errorSlope("stratified", f, exact);
  double zsobol = errorSlope("zsobol", f, exact);
  INFO("slopes: independent " << independent << ", stratified " << stratified << ", zsobol " << zsobol);
  // Jittered sampling in 2D: n^-1; Owen-scrambled nets on smooth functions: n^-1.5.
  REQUIRE(stratified < -0.85);
  REQUIRE(zsobol < -1.2);
  // Control: independent samples converge as n^-1/2.
  REQUIRE(independent > -0.6);
  REQUIRE(independent < -0.4);
}

TEST_CASE("Samplers.DimensionsAreNotCorrelated") {
  // The correlation of every two of the first 12 values of a stream (drawn as a path draws
  // them: pairs and single values mixed), over 64 samples in each of 32 x 32 pixels.
  const int side = 32, dims = 12;
  const bool pair[dims] = {true, true, true, true, false, true, true, false, false, true, true, false};
  for (auto [name, spp] :
       {std::pair{"independent", 64}, {"stratified", 64}, {"zsobol", 64}, {"stratified", 8}, {"zsobol", 8}}) {
    auto s = makeSampler(name, side, side, spp, 5);
    std::vector<std::vector<double>> values(dims);
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x)
        for (int i = 0; i < spp; ++i) {
          SampleStream stream = s->stream(x, y, uint32_t(i));
          for (int d = 0; d < dims;) {
            if (pair[d] && d + 1 < dims) {
              Vec2f u = stream.next2D();
              values[size_t(d)].push_back(u.x), values[size_t(d + 1)].push_back(u.y);
              d += 2;
            } else {
              values[size_t(d++)].push_back(stream.next1D());
            }
          }
        }
    const double n = double(values[0].size());
    auto correlation = [&](const std::vector<double>& a, const std::vector<double>& b) {
      double sab = 0, saa = 0, sbb = 0;
      for (size_t k = 0; k < a.size(); ++k) {
        double da = a[k] - 0.5, db = b[k] - 0.5;
        sab += da * db, saa += da * da, sbb += db * db;
      }
      return sab / std::sqrt(saa * sbb);
    };
    const double bound = 5 / std::sqrt(n);  // five standard deviations of an uncorrelated estimate
    for (int i = 0; i < dims; ++i) {
      double mean = 0;
      for (double v : values[size_t(i)]) mean += v / n;
      REQUIRE(std::abs(mean - 0.5) < bound);
      for (int j = i + 1; j < dims; ++j) {
        INFO(name << ": dimensions " << i << " and " << j);
        REQUIRE(std::abs(correlation(values[size_t(i)], values[size_t(j)])) < bound);
      }
    }
    // Control: a dimension that repeats another one in 10% of the samples is caught.
    std::vector<double> leaky = values[3];
    for (size_t k = 0; k < leaky.size(); k += 10) leaky[k] = values[1][k];
    REQUIRE(std::abs(correlation(values[1], leaky)) > bound);
  }
}

TEST_CASE("Samplers.ImagesIndependentOfThreads") {
  // The same image with 1 and 2 threads, bit for bit, for every sampler; and the samplers
  // do make different images (the key reaches the render).
  std::vector<std::vector<float>> images;
  for (const char* name : {"independent", "stratified", "zsobol"}) {
    std::string text = std::string(R"({"film": {"width": 20, "height": 12, "spp": 8, "sampler": ")") + name +
                       R"(", "aovs": []}, "integrator": {"type": "path", "max_depth": 4},
        "camera": {"type": "perspective", "position": [0, 0, 4], "look_at": [0, 0, 0], "fov": 40},
        "materials": {"m": {"type": "diffuse", "reflectance": 0.6}},
        "lights": [{"type": "area", "radiance": 4, "shape": {"type": "quad", "corner": [-1, 2, -1],
                    "edge_u": [2, 0, 0], "edge_v": [0, 0, 2]}}],
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"},
                    {"type": "quad", "corner": [-3, -1, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6],
                     "material": "m"}]})";
    auto scene = test::scene(text.c_str());
    REQUIRE(scene->film.sampler == name);
    std::vector<float> first;
    for (int threads : {1, 2}) {
      RenderControl control;
      RenderResult r = render(*scene, RenderOptions{0, threads}, control);
      std::vector<float> pixels = r.film.resolve(r.spp, {}).pixels;
      if (threads == 1)
        first = pixels;
      else
        REQUIRE(pixels == first);
    }
    images.push_back(first);
  }
  REQUIRE(images[0] != images[1]);
  REQUIRE(images[1] != images[2]);
}
