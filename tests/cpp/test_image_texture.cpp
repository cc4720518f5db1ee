// The "image" texture (plugin textures): OIIO TextureSystem lookups, the maketx-style
// pre-conversion cache, colour spaces through OCIO, channels, wrap modes, filters and
// projections. Every image is written here, with OIIO, into a temporary folder that is
// also the texture cache ($LANCER_TEXTURE_CACHE) of the test.
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <thread>

#include "core/error.h"
#include "test_helpers.h"

using namespace lancer;
namespace fs = std::filesystem;

namespace {

// A fresh folder with a cache folder inside, set as LANCER_TEXTURE_CACHE; removed at the end.
struct TempDir {
  fs::path root, cache;
  TempDir() {
    static int counter = 0;
    root = fs::temp_directory_path() /
           ("lancer_image_texture_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(root);
    fs::create_directories(root);
    cache = root / "cache";
    ::setenv("LANCER_TEXTURE_CACHE", cache.c_str(), 1);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(root, ec);
    ::unsetenv("LANCER_TEXTURE_CACHE");
  }
  std::string file(const std::string& name) const { return (root / name).string(); }
  std::vector<fs::path> cached() const {
    std::vector<fs::path> files;
    std::error_code ec;
    if (fs::is_directory(cache, ec))
      for (const auto& e : fs::directory_iterator(cache)) files.push_back(e.path());
    return files;
  }
};

// Writes pixels (row-major from the top row, interleaved, given as floats in [0,1] for
// integer types) with OIIO; colorSpace tags oiio:ColorSpace when not empty.
void writeImage(const std::string& path, int w, int h, int channels, OIIO::TypeDesc format,
                const std::vector<float>& pixels, const std::string& colorSpace = "") {
  REQUIRE(pixels.size() == size_t(w * h * channels));
  OIIO::ImageSpec spec(w, h, channels, format);
  if (channels == 4) spec.alpha_channel = 3;
  if (channels == 2) {
    spec.channelnames = {"Y", "A"};
    spec.alpha_channel = 1;
  }
  if (!colorSpace.empty()) spec.attribute("oiio:ColorSpace", colorSpace);
  if (channels == 2 || channels == 4) spec.attribute("oiio:UnassociatedAlpha", 1);
  auto out = OIIO::ImageOutput::create(path);
  REQUIRE(out);
  REQUIRE(out->open(path, spec));
  REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
  REQUIRE(out->close());
}

// Bytes as the floats writeImage takes.
std::vector<float> bytes(std::initializer_list<int> values) {
  std::vector<float> out;
  for (int v : values) out.push_back(float(v) / 255.0f);
  return out;
}

// The scene {"textures": {"t": texture}}, built through the plugin.
std::unique_ptr<RenderScene> sceneWith(const Json& texture) {
  Json j = {{"textures", {{"t", texture}}}};
  return loadSceneJson(j, "test", LANCER_SOURCE_DIR);
}
const Texture& only(const std::unique_ptr<RenderScene>& scene) {
  REQUIRE(scene->textures.size() == 1);
  return *scene->textures[0];
}

TextureQuery at(float u, float v, float dudx = 0, float dvdx = 0, float dudy = 0, float dvdy = 0) {
  TextureQuery q;
  q.uv = {u, v};
  q.dudx = dudx, q.dvdx = dvdx, q.dudy = dudy, q.dvdy = dvdy;
  return q;
}

// The centre of texel (i, j) from the top-left of a w x h image.
TextureQuery texel(int i, int j, int w, int h) {
  return at((i + 0.5f) / float(w), 1.0f - (j + 0.5f) / float(h));
}

// A w x h RGB float image whose texels are all distinct: (i, j) holds (a, a + 0.25, a + 0.5), a = (i + w j) /
// (w h).
std::vector<float> distinct(int w, int h) {
  std::vector<float> px;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      float a = float(i + w * j) / float(w * h);
      px.insert(px.end(), {a, a + 0.25f, a + 0.5f});
    }
  return px;
}
Color distinctTexel(int i, int j, int w, int h) {
  float a = float(i + w * j) / float(w * h);
  return {a, a + 0.25f, a + 0.5f};
}

void requireColor(const Color& got, const Color& expected, double tol) {
  INFO("got " << got.x << " " << got.y << " " << got.z << ", expected " << expected.x << " " << expected.y
              << " " << expected.z);
  REQUIRE(std::abs(got.x - expected.x) <= tol);
  REQUIRE(std::abs(got.y - expected.y) <= tol);
  REQUIRE(std::abs(got.z - expected.z) <= tol);
}

double srgbToLinear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

const char* const kFilters[] = {"trilinear", "anisotropic", "bilinear", "closest"};
const char* const kWraps[] = {"periodic", "clamp", "black", "mirror"};

}  // namespace

TEST_CASE("ImageTexture.ConstantImageIsExactForEveryFootprintFilterAndWrap") {
  TempDir dir;
  const Color value(0.25f, 0.5f, 0.75f);
  const int w = 32, h = 16;  // not square: the MIP levels reach 1 x 1 along one axis first
  std::vector<float> px;
  for (int i = 0; i < w * h; ++i) px.insert(px.end(), {value.x, value.y, value.z});
  writeImage(dir.file("constant.exr"), w, h, 3, OIIO::TypeDesc::FLOAT, px);
  for (const char* filter : kFilters)
    for (const char* wrap : kWraps) {
      auto scene = sceneWith(
          {{"type", "image"}, {"file", dir.file("constant.exr")}, {"filter", filter}, {"wrap", wrap}});
      const Texture& t = only(scene);
      INFO(filter << " " << wrap);
      const bool black = std::string(wrap) == "black";
      // Black wrap is black outside [0,1]: only footprints inside the image see the constant.
      for (Vec2f uv : {Vec2f(0.5f, 0.5f), Vec2f(0.3f, 0.7f), Vec2f(0.61f, 0.27f)}) {
        requireColor(t.evaluate(at(uv.x, uv.y)), value, 1e-6);                                 // point lookup
        requireColor(t.evaluate(at(uv.x, uv.y, 0.01f, 0.002f, -0.001f, 0.02f)), value, 1e-6);  // small
        requireColor(t.evaluate(at(uv.x, uv.y, 0.004f, 0.0f, 0.0f, 0.004f)), value, 1e-6);  // about a texel
        if (!black) {
          requireColor(t.evaluate(at(uv.x, uv.y, 3.0f, 0.5f, -0.2f, 2.0f)), value, 1e-6);  // huge
          requireColor(t.evaluate(at(uv.x, uv.y, 100.0f, 0.0f, 0.0f, 0.001f)), value,
                       1e-6);  // very anisotropic
        }
      }
      if (!black) {
        for (Vec2f uv : {Vec2f(-3.7f, 12.2f), Vec2f(0.0f, 1.0f), Vec2f(1.0f, 0.0f)}) {
          requireColor(t.evaluate(at(uv.x, uv.y)), value, 1e-6);
          requireColor(t.evaluate(at(uv.x, uv.y, 0.05f, 0.0f, 0.0f, 0.05f)), value, 1e-6);
        }
      }
      REQUIRE(t.evaluateScalar(at(0.5f, 0.5f)) == Approx(0.5).margin(1e-6));
      REQUIRE(t.evaluateAlpha(at(0.5f, 0.5f)) == Approx(0.5).margin(1e-6));  // no alpha: the scalar
      requireColor(t.maxValue(), value, 0);
    }
}

TEST_CASE("ImageTexture.EachTexelAtItsCentre") {
  TempDir dir;
  const int w = 4, h = 4;
  writeImage(dir.file("distinct.exr"), w, h, 3, OIIO::TypeDesc::FLOAT, distinct(w, h));
  for (const char* filter : {"closest", "bilinear", "trilinear", "anisotropic"}) {
    auto scene = sceneWith({{"type", "image"}, {"file", dir.file("distinct.exr")}, {"filter", filter}});
    const Texture& t = only(scene);
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        INFO(filter << " texel " << i << "," << j);
        requireColor(t.evaluate(texel(i, j, w, h)), distinctTexel(i, j, w, h), 1e-6);
      }
    requireColor(t.maxValue(), distinctTexel(w - 1, h - 1, w, h), 0);
  }
  // Closest: anywhere inside a texel gives that texel; bilinear halfway between two
  // horizontal neighbours gives their mean.
  auto closest = sceneWith({{"type", "image"}, {"file", dir.file("distinct.exr")}, {"filter", "closest"}});
  requireColor(only(closest).evaluate(at(0.26f, 0.99f)), distinctTexel(1, 0, w, h), 1e-6);
  requireColor(only(closest).evaluate(at(0.74f, 0.01f)), distinctTexel(2, 3, w, h), 1e-6);
  auto bilinear = sceneWith({{"type", "image"}, {"file", dir.file("distinct.exr")}, {"filter", "bilinear"}});
  Color mean = (distinctTexel(1, 2, w, h) + distinctTexel(2, 2, w, h)) * 0.5f;
  requireColor(only(bilinear).evaluate(at(0.5f, 1.0f - 2.5f / 4)), mean, 1e-6);
}

TEST_CASE("ImageTexture.WrapModes") {
  TempDir dir;
  // 2 x 2: column 0 is texel A (top) / C (bottom), column 1 is B / D. u = 1.25 is the centre
  // of the texel just right of the image, u = -0.25 that just left of it.
  const int w = 2, h = 2;
  writeImage(dir.file("wrap.exr"), w, h, 3, OIIO::TypeDesc::FLOAT, distinct(w, h));
  const float vTop = 0.75f, vBottom = 0.25f;
  struct Expect {
    const char* wrap;
    int right, left;  // the column u = 1.25 and u = -0.25 read; -1: black
  };
  for (const char* filter : {"closest", "bilinear"})
    for (Expect e :
         {Expect{"periodic", 0, 1}, Expect{"clamp", 1, 0}, Expect{"mirror", 1, 0}, Expect{"black", -1, -1}}) {
      INFO(filter << " " << e.wrap);
      auto scene = sceneWith(
          {{"type", "image"}, {"file", dir.file("wrap.exr")}, {"filter", filter}, {"wrap", e.wrap}});
      const Texture& t = only(scene);
      auto expected = [&](int column, int row) {
        return column < 0 ? Color(0.0f) : distinctTexel(column, row, w, h);
      };
      requireColor(t.evaluate(at(1.25f, vTop)), expected(e.right, 0), 1e-6);
      requireColor(t.evaluate(at(-0.25f, vBottom)), expected(e.left, 1), 1e-6);
      // The same along v: v = 1.25 is above the top row, v = -0.25 below the bottom one.
      int above = e.right < 0 ? -1 : (std::string(e.wrap) == "periodic" ? 1 : 0);
      int below = e.right < 0 ? -1 : (std::string(e.wrap) == "periodic" ? 0 : 1);
      requireColor(t.evaluate(at(0.25f, 1.25f)), above < 0 ? Color(0.0f) : distinctTexel(0, above, w, h),
                   1e-6);
      requireColor(t.evaluate(at(0.75f, -0.25f)), below < 0 ? Color(0.0f) : distinctTexel(1, below, w, h),
                   1e-6);
    }
  // wrap_u / wrap_v override wrap per axis.
  auto mixed = sceneWith({{"type", "image"},
                          {"file", dir.file("wrap.exr")},
                          {"filter", "closest"},
                          {"wrap", "black"},
                          {"wrap_u", "periodic"}});
  requireColor(only(mixed).evaluate(at(1.25f, vTop)), distinctTexel(0, 0, w, h), 1e-6);
  requireColor(only(mixed).evaluate(at(0.25f, 1.25f)), Color(0.0f), 1e-6);
}

TEST_CASE("ImageTexture.UvScaleOffsetAndScale") {
  TempDir dir;
  writeImage(dir.file("distinct.exr"), 4, 4, 3, OIIO::TypeDesc::FLOAT, distinct(4, 4));
  auto scene = sceneWith({{"type", "image"},
                          {"file", dir.file("distinct.exr")},
                          {"filter", "closest"},
                          {"uv_scale", {2, 0.5}},
                          {"uv_offset", {0.25, 0.5}},
                          {"scale", {1, 2, 0.5}}});
  const Texture& t = only(scene);
  // s = 0.1 * 2 + 0.25 = 0.45 (column 1), 1 - t = 0.6 * 0.5 + 0.5 = 0.8, so t = 0.2 (row 0).
  Color c = distinctTexel(1, 0, 4, 4);
  requireColor(t.evaluate(at(0.1f, 0.6f)), c * Color(1, 2, 0.5f), 1e-6);
  REQUIRE(t.evaluateScalar(at(0.1f, 0.6f)) == Approx((c.x + 2 * c.y + 0.5 * c.z) / 3).margin(1e-6));
  requireColor(t.maxValue(), distinctTexel(3, 3, 4, 4) * Color(1, 2, 0.5f), 1e-6);
}

TEST_CASE("ImageTexture.ColourSpaces") {
  TempDir dir;
  const double linear128 = srgbToLinear(128.0 / 255.0);
  REQUIRE(linear128 == Approx(0.2158605).margin(1e-6));
  std::vector<float> grey128 = bytes({128, 128, 128, 128, 128, 128, 128, 128, 128, 128, 128, 128});
  writeImage(dir.file("grey.png"), 2, 2, 3, OIIO::TypeDesc::UINT8, grey128);  // PNG: tagged sRGB
  writeImage(dir.file("grey.tif"), 2, 2, 3, OIIO::TypeDesc::UINT8, grey128);  // untagged 8-bit
  for (const char* file : {"grey.png", "grey.tif"}) {
    INFO(file);
    auto srgb = sceneWith({{"type", "image"}, {"file", dir.file(file)}});
    requireColor(only(srgb).evaluate(at(0.5f, 0.5f)), Color(float(linear128)), 1e-3);
    auto named = sceneWith({{"type", "image"}, {"file", dir.file(file)}, {"colorspace", "sRGB"}});
    requireColor(only(named).evaluate(at(0.5f, 0.5f)), Color(float(linear128)), 1e-3);
    for (const char* raw : {"raw", "Raw", "data"}) {  // name, alias and role of the data space
      auto data = sceneWith({{"type", "image"}, {"file", dir.file(file)}, {"colorspace", raw}});
      requireColor(only(data).evaluate(at(0.5f, 0.5f)), Color(128.0f / 255.0f), 1e-6);
      requireColor(only(data).maxValue(), Color(128.0f / 255.0f), 1e-6);
    }
  }
  // Float data is linear unless told otherwise; told sRGB, it is decoded.
  writeImage(dir.file("half.exr"), 2, 2, 3, OIIO::TypeDesc::FLOAT, std::vector<float>(12, 0.5f));
  auto linear = sceneWith({{"type", "image"}, {"file", dir.file("half.exr")}});
  requireColor(only(linear).evaluate(at(0.5f, 0.5f)), Color(0.5f), 1e-6);
  auto decoded = sceneWith({{"type", "image"}, {"file", dir.file("half.exr")}, {"colorspace", "sRGB"}});
  requireColor(only(decoded).evaluate(at(0.5f, 0.5f)), Color(float(srgbToLinear(0.5))), 1e-5);
  // A scene-linear alias needs no conversion either.
  auto alias = sceneWith({{"type", "image"}, {"file", dir.file("half.exr")}, {"colorspace", "lin_rec709"}});
  requireColor(only(alias).evaluate(at(0.5f, 0.5f)), Color(0.5f), 1e-6);
}

TEST_CASE("ImageTexture.PreConversionCache") {
  TempDir dir;
  writeImage(dir.file("grey.png"), 4, 4, 3, OIIO::TypeDesc::UINT8, std::vector<float>(48, 0.5f));
  const Json texture = {{"type", "image"}, {"file", dir.file("grey.png")}};
  REQUIRE(dir.cached().empty());
  auto first = sceneWith(texture);
  auto files = dir.cached();
  REQUIRE(files.size() == 1);  // one entry, no temporary left behind
  REQUIRE(files[0].extension() == ".tx");
  REQUIRE(files[0].filename().string()[0] != '.');
  const auto written = fs::last_write_time(files[0]);
  {
    auto in = OIIO::ImageInput::open(files[0].string());
    REQUIRE(in);
    REQUIRE(in->spec().tile_width > 0);
    REQUIRE(in->seek_subimage(0, 2));  // 4x4, 2x2, 1x1
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  auto second = sceneWith(texture);
  REQUIRE(dir.cached() == files);
  REQUIRE(fs::last_write_time(files[0]) == written);  // reused, not rewritten
  requireColor(only(second).evaluate(at(0.5f, 0.5f)), only(first).evaluate(at(0.5f, 0.5f)), 0);
  // Another wrap mode or colour space is another entry; so is an edited source.
  auto clamped = sceneWith({{"type", "image"}, {"file", dir.file("grey.png")}, {"wrap", "clamp"}});
  REQUIRE(dir.cached().size() == 2);
  auto raw = sceneWith({{"type", "image"}, {"file", dir.file("grey.png")}, {"colorspace", "raw"}});
  REQUIRE(dir.cached().size() == 3);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  writeImage(dir.file("grey.png"), 4, 4, 3, OIIO::TypeDesc::UINT8, std::vector<float>(48, 1.0f));
  auto edited = sceneWith(texture);
  REQUIRE(dir.cached().size() == 4);
  requireColor(only(edited).evaluate(at(0.5f, 0.5f)), Color(1.0f), 1e-6);

  // A tiled, MIP-mapped linear file is read where it is: nothing is written.
  TempDir plain;
  writeImage(plain.file("src.exr"), 8, 8, 3, OIIO::TypeDesc::FLOAT, distinct(8, 8));
  OIIO::ImageSpec config;
  REQUIRE(OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, plain.file("src.exr"),
                                           plain.file("tiled.exr"), config));
  auto tiled = sceneWith({{"type", "image"}, {"file", plain.file("tiled.exr")}, {"filter", "closest"}});
  REQUIRE(plain.cached().empty());
  requireColor(only(tiled).evaluate(texel(1, 0, 8, 8)), distinctTexel(1, 0, 8, 8), 1e-6);
  // ... also as raw data.
  auto tiledRaw = sceneWith({{"type", "image"}, {"file", plain.file("tiled.exr")}, {"colorspace", "raw"}});
  REQUIRE(plain.cached().empty());
}

TEST_CASE("ImageTexture.SingleChannelHeight") {
  TempDir dir;
  // A 4 x 1 height ramp, 8-bit raw data.
  writeImage(dir.file("height.png"), 4, 1, 1, OIIO::TypeDesc::UINT8, bytes({0, 64, 128, 255}));
  auto scene = sceneWith({{"type", "image"},
                          {"file", dir.file("height.png")},
                          {"colorspace", "raw"},
                          {"filter", "closest"},
                          {"scale", 2}});
  const Texture& t = only(scene);
  const int values[4] = {0, 64, 128, 255};
  for (int i = 0; i < 4; ++i) {
    INFO("texel " << i);
    float h = 2.0f * float(values[i]) / 255.0f;
    REQUIRE(t.evaluateScalar(texel(i, 0, 4, 1)) == Approx(h).margin(1e-6));
    requireColor(t.evaluate(texel(i, 0, 4, 1)), Color(h), 1e-6);            // grey replicated
    REQUIRE(t.evaluateAlpha(texel(i, 0, 4, 1)) == Approx(h).margin(1e-6));  // no alpha: the scalar
  }
  requireColor(t.maxValue(), Color(2.0f), 1e-6);
  // Untold, an 8-bit grey image is sRGB.
  auto srgb = sceneWith({{"type", "image"}, {"file", dir.file("height.png")}, {"filter", "closest"}});
  REQUIRE(only(srgb).evaluateScalar(texel(2, 0, 4, 1)) == Approx(srgbToLinear(128.0 / 255.0)).margin(1e-3));
}

TEST_CASE("ImageTexture.AlphaChannel") {
  TempDir dir;
  // 2 x 1 RGBA: an opaque red texel and a half-transparent (200, 100, 50) one.
  writeImage(dir.file("rgba.png"), 2, 1, 4, OIIO::TypeDesc::UINT8,
             bytes({255, 0, 0, 255, 200, 100, 50, 128}));
  auto scene = sceneWith({{"type", "image"}, {"file", dir.file("rgba.png")}, {"filter", "closest"}});
  const Texture& t = only(scene);
  REQUIRE(t.evaluateAlpha(texel(0, 0, 2, 1)) == Approx(1.0).margin(1e-6));
  REQUIRE(t.evaluateAlpha(texel(1, 0, 2, 1)) == Approx(128.0 / 255.0).margin(1e-3));  // alpha is not decoded
  requireColor(t.evaluate(texel(0, 0, 2, 1)), Color(1, 0, 0), 1e-6);
  // Straight alpha: the colour is the texel's own, not multiplied by its coverage.
  requireColor(t.evaluate(texel(1, 0, 2, 1)),
               Color(float(srgbToLinear(200 / 255.0)), float(srgbToLinear(100 / 255.0)),
                     float(srgbToLinear(50 / 255.0))),
               1e-3);
  // Raw data keeps the bytes.
  auto raw = sceneWith(
      {{"type", "image"}, {"file", dir.file("rgba.png")}, {"filter", "closest"}, {"colorspace", "raw"}});
  REQUIRE(only(raw).evaluateAlpha(texel(1, 0, 2, 1)) == Approx(128.0 / 255.0).margin(1e-6));
  requireColor(only(raw).evaluate(texel(1, 0, 2, 1)), Color(200 / 255.0f, 100 / 255.0f, 50 / 255.0f), 1e-6);

  // Grey + alpha: the grey is decoded and replicated, the alpha kept.
  writeImage(dir.file("ya.png"), 1, 1, 2, OIIO::TypeDesc::UINT8, bytes({128, 64}));
  auto ya = sceneWith({{"type", "image"}, {"file", dir.file("ya.png")}});
  requireColor(only(ya).evaluate(at(0.5f, 0.5f)), Color(float(srgbToLinear(128 / 255.0))), 1e-3);
  REQUIRE(only(ya).evaluateAlpha(at(0.5f, 0.5f)) == Approx(64 / 255.0).margin(1e-3));
}

TEST_CASE("ImageTexture.Projections") {
  TempDir dir;
  const int w = 4, h = 4;
  writeImage(dir.file("distinct.exr"), w, h, 3, OIIO::TypeDesc::FLOAT, distinct(w, h));
  auto textureWith = [&](const Json& mapping) {
    return sceneWith(
        {{"type", "image"}, {"file", dir.file("distinct.exr")}, {"filter", "closest"}, {"mapping", mapping}});
  };
  auto centreU = [&](int i) { return (i + 0.5f) / w; };
  auto centreV = [&](int j) { return 1.0f - (j + 0.5f) / h; };
  auto queryAt = [](Vec3f objectP, Vec3f objectN = Vec3f(0, 0, 1)) {
    TextureQuery q;
    q.objectP = objectP;
    q.p = Vec3f(100, 100, 100);  // object space is the default: world must not matter
    q.objectN = objectN;
    q.n = Vec3f(0, 0, 1);
    return q;
  };

  SECTION("planar") {
    auto scene = textureWith({{"type", "planar"}});
    auto placed =
        textureWith({{"type", "planar"}, {"transform", {{{"scale", 2}}, {{"translate", {1, 0, 0}}}}}});
    auto world = textureWith({{"type", "planar"}, {"space", "world"}});
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        INFO("texel " << i << "," << j);
        requireColor(only(scene).evaluate(queryAt({centreU(i), centreV(j), 7.0f})), distinctTexel(i, j, w, h),
                     1e-6);
        // Placed by scale 2 then translate x by 1: the point (2u + 1, 2v) projects to (u, v).
        requireColor(only(placed).evaluate(queryAt({2 * centreU(i) + 1, 2 * centreV(j), -3.0f})),
                     distinctTexel(i, j, w, h), 1e-6);
        TextureQuery q = queryAt({0.01f, 0.01f, 0});
        q.p = {centreU(i), centreV(j), 5};
        requireColor(only(world).evaluate(q), distinctTexel(i, j, w, h), 1e-6);
      }
  }

  SECTION("spherical") {
    auto scene = textureWith({{"type", "spherical"}});
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        INFO("texel " << i << "," << j);
        // u = azimuth about +y from +x towards -z; v = polar angle from -y.
        float phi = 2 * float(M_PI) * centreU(i), theta = float(M_PI) * centreV(j), r = 2.5f;
        Vec3f p(r * std::sin(theta) * std::cos(phi), -r * std::cos(theta),
                -r * std::sin(theta) * std::sin(phi));
        requireColor(only(scene).evaluate(queryAt(p)), distinctTexel(i, j, w, h), 1e-6);
      }
  }

  SECTION("cylindrical") {
    auto scene = textureWith({{"type", "cylindrical"}});
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        INFO("texel " << i << "," << j);
        float phi = 2 * float(M_PI) * centreU(i), r = 0.3f;
        Vec3f p(r * std::cos(phi), centreV(j), -r * std::sin(phi));
        requireColor(only(scene).evaluate(queryAt(p)), distinctTexel(i, j, w, h), 1e-6);
      }
  }

  SECTION("box") {
    auto scene = textureWith({{"type", "box"}});
    struct Face {
      Vec3f n;
      std::function<Vec3f(float, float)> point;  // the point of the unit cube's face at (u, v)
    };
    const Face faces[] = {
        {{1, 0.3f, -0.2f}, [](float u, float v) { return Vec3f(1, v, 1 - u); }},
        {{-1, 0.2f, 0.1f}, [](float u, float v) { return Vec3f(0, v, u); }},
        {{0.1f, 1, 0.3f}, [](float u, float v) { return Vec3f(u, 1, 1 - v); }},
        {{0.3f, -1, -0.1f}, [](float u, float v) { return Vec3f(u, 0, v); }},
        {{0.2f, -0.4f, 1}, [](float u, float v) { return Vec3f(u, v, 1); }},
        {{-0.2f, 0.1f, -1}, [](float u, float v) { return Vec3f(1 - u, v, 0); }},
    };
    for (const Face& f : faces)
      for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
          INFO("normal " << f.n.x << "," << f.n.y << "," << f.n.z << " texel " << i << "," << j);
          Vec3f n = normalize(f.n);
          requireColor(only(scene).evaluate(queryAt(f.point(centreU(i), centreV(j)), n)),
                       distinctTexel(i, j, w, h), 1e-6);
        }
  }
}

TEST_CASE("ImageTexture.ProjectionFootprints") {
  TempDir dir;
  // 64 x 64: columns 0 and 63 are 1, the rest 0. A lookup on the spherical seam (u = 0)
  // with a footprint of a fraction of a texel reads those two columns; a footprint
  // blown up by the seam would read the image's mean, 1/32.
  const int w = 64, h = 64;
  std::vector<float> px;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) px.push_back(i == 0 || i == w - 1 ? 1.0f : 0.0f);
  writeImage(dir.file("seam.exr"), w, h, 1, OIIO::TypeDesc::FLOAT, px);
  for (const char* type : {"spherical", "cylindrical"}) {
    INFO(type);
    auto scene =
        sceneWith({{"type", "image"}, {"file", dir.file("seam.exr")}, {"mapping", {{"type", type}}}});
    for (float z : {0.0f, 1e-4f, -1e-4f}) {  // on the seam and just either side
      TextureQuery q;
      q.objectP = {1, 0.1f, z};
      q.dpdx = {0, 0, 0.02f};  // a third of a texel of azimuth, across the seam
      q.dpdy = {0, 0.01f, 0};
      float v = only(scene).evaluateScalar(q);
      INFO("z " << z << " value " << v);
      REQUIRE(v > 0.5f);
    }
  }
  // Planar: the footprint follows dp/dx through the transform; a constant image stays exact.
  std::vector<float> constant(16 * 16, 0.375f);
  writeImage(dir.file("constant.exr"), 16, 16, 1, OIIO::TypeDesc::FLOAT, constant);
  auto planar = sceneWith({{"type", "image"},
                           {"file", dir.file("constant.exr")},
                           {"mapping", {{"type", "planar"}, {"transform", {{{"scale", 0.01}}}}}}});
  TextureQuery q;
  q.objectP = {0.001f, 0.002f, 0};
  q.dpdx = {0.005f, 0, 0};  // half the image per pixel after the scale
  q.dpdy = {0, 0.0001f, 0.3f};
  REQUIRE(only(planar).evaluateScalar(q) == Approx(0.375).margin(1e-6));
}

TEST_CASE("ImageTexture.Errors") {
  TempDir dir;
  writeImage(dir.file("ok.png"), 2, 2, 3, OIIO::TypeDesc::UINT8, std::vector<float>(12, 0.5f));
  { std::ofstream(dir.file("broken.png")) << "not an image"; }
  auto fails = [](const Json& texture) { return sceneWith(texture); };
  using Catch::Contains;
  using Catch::StartsWith;
  REQUIRE_THROWS_WITH(fails({{"type", "image"}, {"file", dir.file("none.png")}}),
                      StartsWith("test: textures.t.file: file not found: "));
  REQUIRE_THROWS_WITH(fails({{"type", "image"}, {"file", dir.file("broken.png")}}),
                      "test: textures.t.file: " + dir.file("broken.png") + ": Not a PNG file");
  { std::ofstream(dir.file("what.xyz")) << "not an image"; }
  REQUIRE_THROWS_WITH(fails({{"type", "image"}, {"file", dir.file("what.xyz")}}),
                      StartsWith("test: textures.t.file: OpenImageIO could not find a format reader for \"" +
                                 dir.file("what.xyz") + "\""));
  REQUIRE_THROWS_WITH(
      fails({{"type", "image"}, {"file", dir.file("ok.png")}, {"colorspace", "ACEScg"}}),
      "test: textures.t.colorspace: unknown colour space 'ACEScg' (known: Linear Rec.709, sRGB, Raw)");
  REQUIRE_THROWS_WITH(
      fails({{"type", "image"}, {"file", dir.file("ok.png")}, {"wrap", "repeat"}}),
      "test: textures.t.wrap: expected one of 'periodic', 'clamp', 'black', 'mirror', got 'repeat'");
  REQUIRE_THROWS_WITH(fails({{"type", "image"}, {"file", dir.file("ok.png")}, {"wrap_v", "tile"}}),
                      StartsWith("test: textures.t.wrap_v: expected one of"));
  REQUIRE_THROWS_WITH(fails({{"type", "image"}, {"file", dir.file("ok.png")}, {"filter", "cubic"}}),
                      "test: textures.t.filter: expected one of 'trilinear', 'anisotropic', 'bilinear', "
                      "'closest', got 'cubic'");
  REQUIRE_THROWS_WITH(fails({{"type", "image"}, {"file", dir.file("ok.png")}, {"uv_scale", {1, 0}}}),
                      "test: textures.t.uv_scale: expected non-zero scales, got [1,0]");
  REQUIRE_THROWS_WITH(fails({{"type", "image"}, {"file", dir.file("ok.png")}, {"uv_offset", {1, 2, 3}}}),
                      "test: textures.t.uv_offset: expected a number or two numbers, got [1,2,3]");
  REQUIRE_THROWS_WITH(
      fails({{"type", "image"}, {"file", dir.file("ok.png")}, {"mapping", {{"type", "conic"}}}}),
      StartsWith("test: textures.t.mapping.type: expected one of 'uv', 'planar'"));
  REQUIRE_THROWS_WITH(fails({{"type", "image"},
                             {"file", dir.file("ok.png")},
                             {"mapping", {{"type", "uv"}, {"space", "world"}}}}),
                      StartsWith("test: textures.t.mapping.space: applies to the projections"));
  REQUIRE_THROWS_WITH(
      fails({{"type", "image"}, {"file", dir.file("ok.png")}, {"mapping", {{"type", "box"}, {"size", 1}}}}),
      "test: textures.t.mapping.size: unknown key");
  REQUIRE_THROWS_WITH(fails({{"type", "image"},
                             {"file", dir.file("ok.png")},
                             {"mapping", {{"type", "planar"}, {"transform", {{{"scale", 0}}}}}}}),
                      "test: textures.t.mapping.transform[0].scale: expected a non-zero scale, got 0");
  REQUIRE_THROWS_WITH(fails({{"type", "image"}}), "test: textures.t.file: missing required key");
  // The OCIO config is found as the core finds it (lancer::ocioConfigPath()).
  const char* configured = std::getenv("LANCER_OCIO_CONFIG");
  const std::string saved = configured ? configured : "";
  ::setenv("LANCER_OCIO_CONFIG", dir.file("none.ocio").c_str(), 1);
  REQUIRE_THROWS_WITH(fails({{"type", "image"}, {"file", dir.file("ok.png")}}),
                      "test: textures.t: " + dir.file("none.ocio") +
                          ": OCIO config not found (set LANCER_OCIO_CONFIG to override)");
  if (configured)
    ::setenv("LANCER_OCIO_CONFIG", saved.c_str(), 1);
  else
    ::unsetenv("LANCER_OCIO_CONFIG");
  REQUIRE_NOTHROW(fails({{"type", "image"}, {"file", dir.file("ok.png")}, {"colorspace", "raw"}}));
  // Only the accepted texture was converted.
  REQUIRE(dir.cached().size() == 1);
}

// Not run by default: `lancer_tests "[.bench]" -s` prints the cost of one lookup.
TEST_CASE("ImageTexture.LookupCost", "[.bench]") {
  TempDir dir;
  const int n = 1024;
  std::vector<float> px(size_t(n) * n * 3);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uniform(0, 1);
  for (float& v : px) v = uniform(rng);
  writeImage(dir.file("noise.exr"), n, n, 3, OIIO::TypeDesc::HALF, px);
  // Random points, and a coherent sweep (one row of texel centres after another, as
  // primary rays of a textured plane would ask).
  std::vector<TextureQuery> randomQueries, coherentQueries;
  for (int i = 0; i < 1 << 16; ++i) {
    float s = uniform(rng), t = uniform(rng);  // drawn in order: not as arguments
    randomQueries.push_back(at(s, t));
  }
  for (int i = 0; i < 1 << 16; ++i) coherentQueries.push_back(texel(i % n, i / n, n, n));
  for (const char* filter : kFilters) {
    auto scene = sceneWith({{"type", "image"}, {"file", dir.file("noise.exr")}, {"filter", filter}});
    const Texture& t = only(scene);
    for (int order = 0; order < 2; ++order)
      for (float footprint : {0.0f, 1.0f / n, 8.0f / n}) {
        std::vector<TextureQuery>& queries = order == 0 ? randomQueries : coherentQueries;
        for (TextureQuery& q : queries) q.dudx = q.dvdy = footprint, q.dvdx = footprint * 0.3f, q.dudy = 0;
        Color sum(0.0f);
        for (const TextureQuery& q : queries) sum += t.evaluate(q);  // warm the cache
        auto start = std::chrono::steady_clock::now();
        const int rounds = 8;
        for (int r = 0; r < rounds; ++r)
          for (const TextureQuery& q : queries) sum += t.evaluate(q);
        double ns =
            std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count() /
            (double(rounds) * queries.size());
        WARN(filter << (order == 0 ? ", random" : ", coherent") << ", footprint " << footprint * n
                    << " texels: " << ns << " ns per lookup (" << sum.x << ")");
      }
  }
}
