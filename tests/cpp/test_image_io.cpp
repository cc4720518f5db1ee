// Image output: EXR round trips, the OCIO display pipeline, and atomic writes.
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <string>

#include "core/error.h"
#include "core/image/image_io.h"

namespace fs = std::filesystem;
using lancer::ImageChannels;

namespace {

// A fresh folder per test, removed afterwards.
struct TempDir {
  fs::path path;
  TempDir() {
    static int counter = 0;
    path = fs::temp_directory_path() /
           ("lancer_image_io_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::set<std::string> entries() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(path)) names.insert(e.path().filename().string());
    return names;
  }
};

ImageChannels rgbImage(int width, int height, std::vector<float> pixels) {
  ImageChannels image;
  image.width = width;
  image.height = height;
  image.channelNames = {"R", "G", "B"};
  image.pixels = std::move(pixels);
  return image;
}

// The preview's bytes, recovered exactly from OIIO's byte/255 float conversion.
std::vector<int> previewBytes(const std::string& path) {
  ImageChannels read = lancer::readImage(path);
  std::vector<int> bytes;
  for (float v : read.pixels) bytes.push_back(int(std::lround(v * 255.0f)));
  return bytes;
}

std::string errorMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const lancer::Error& e) {
    return e.what();
  }
  return "<no error>";
}

// Sets an environment variable for one scope and restores the previous value.
struct ScopedEnv {
  std::string name;
  std::optional<std::string> old;
  ScopedEnv(std::string n, const std::string& value) : name(std::move(n)) {
    if (const char* v = std::getenv(name.c_str())) old = v;
    ::setenv(name.c_str(), value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old)
      ::setenv(name.c_str(), old->c_str(), 1);
    else
      ::unsetenv(name.c_str());
  }
};

}  // namespace

TEST_CASE("EXR round trip keeps channel order, exact floats and attributes", "[image_io]") {
  TempDir dir;
  ImageChannels image;
  image.width = 5;
  image.height = 3;
  image.channelNames = {"R",        "G",   "B",   "A",   "albedo.R", "albedo.G",
                        "albedo.B", "N.X", "N.Y", "N.Z", "Z"};
  const size_t n = image.channelNames.size();
  // Values a half-float or lossy path would change: thirds, tiny, huge, negative, denormal.
  for (size_t i = 0; i < size_t(image.width * image.height) * n; ++i)
    image.pixels.push_back(float(i) / 3.0f - 7.0f);
  image.pixels[0] = 1e-30f;
  image.pixels[1] = 3.0e38f;
  image.pixels[2] = std::numeric_limits<float>::denorm_min();
  image.pixels[3] = -0.1f;
  image.attributes = {{"lancer:version", std::string("0.1.0")},
                      {"lancer:spp", 256},
                      {"lancer:seed", 42},
                      {"lancer:scene_hash", std::string("9f86d081884c7d65")},
                      {"lancer:time", 1.25f}};
  const std::string path = (dir.path / "render.exr").string();
  lancer::writeExr(image, path);

  ImageChannels read = lancer::readImage(path);
  CHECK(read.width == image.width);
  CHECK(read.height == image.height);
  CHECK(read.channelNames == image.channelNames);
  REQUIRE(read.pixels.size() == image.pixels.size());
  bool exact = true;
  for (size_t i = 0; i < image.pixels.size(); ++i)
    exact = exact && read.pixels[i] == image.pixels[i];
  CHECK(exact);

  for (const lancer::ImageAttribute& written : image.attributes) {
    INFO(written.name);
    auto it = std::find_if(read.attributes.begin(), read.attributes.end(),
                           [&](const auto& a) { return a.name == written.name; });
    REQUIRE(it != read.attributes.end());
    CHECK(it->value == written.value);
  }
  // The bookkeeping attribute that restores the order is not surfaced.
  for (const auto& a : read.attributes) CHECK(a.name != "lancer:channels");

  // The file itself: 32-bit float in every channel, zip, Rec.709/D65 chromaticities.
  auto in = OIIO::ImageInput::open(path);
  REQUIRE(in);
  const OIIO::ImageSpec& spec = in->spec();
  for (int c = 0; c < spec.nchannels; ++c) CHECK(spec.channelformat(c) == OIIO::TypeDesc::FLOAT);
  CHECK(spec.get_string_attribute("compression") == "zip");
  const OIIO::ParamValue* chroma = spec.find_attribute("chromaticities");
  REQUIRE(chroma);
  REQUIRE(chroma->type() == OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8));
  const float* xy = static_cast<const float*>(chroma->data());
  const float rec709[8] = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};
  for (int i = 0; i < 8; ++i) CHECK(xy[i] == rec709[i]);
  in->close();
}

TEST_CASE("the standard view applies the sRGB encoding", "[image_io]") {
  TempDir dir;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  // 0.18 -> 1.055 * 0.18^(1/2.4) - 0.055 = 0.4614 -> 117.65 -> 118; the toe: 0.002 * 12.92 * 255
  // = 6.59 -> 7. Above 1 and below 0 clamp; NaN and Inf become 0.
  ImageChannels image = rgbImage(4, 1, {0.18f, 1.0f, 0.0f,  0.002f, 4.0f, -1.0f,
                                        nan,   inf,  -inf,  0.5f,   0.5f, 0.5f});
  const std::string path = (dir.path / "preview.png").string();
  lancer::writePreview(image, path);
  CHECK(previewBytes(path) == std::vector<int>{118, 255, 0, 7, 255, 0, 0, 0, 0, 188, 188, 188});
}

TEST_CASE("the raw view passes values through", "[image_io]") {
  TempDir dir;
  // 0.5 * 255 = 127.5 rounds half away from zero -> 128.
  ImageChannels image = rgbImage(2, 1, {0.5f, 0.18f, 1.0f, 0.0f, 2.0f, -0.5f});
  const std::string path = (dir.path / "raw.png").string();
  lancer::writePreview(image, path, "raw");
  CHECK(previewBytes(path) == std::vector<int>{128, 46, 255, 0, 255, 0});
}

TEST_CASE("previews use the first three channels of a multi-channel image", "[image_io]") {
  TempDir dir;
  ImageChannels image;
  image.width = 1;
  image.height = 1;
  image.channelNames = {"R", "G", "B", "A", "Z"};
  image.pixels = {1.0f, 0.0f, 0.18f, 0.25f, 100.0f};
  const std::string path = (dir.path / "beauty.jpg").string();
  lancer::writePreview(image, path);
  ImageChannels read = lancer::readImage(path);
  CHECK(read.width == 1);
  CHECK(read.channelNames.size() == 3);
  // JPEG is lossy; only check it is roughly the encoded colour.
  CHECK(read.pixels[0] == Approx(1.0f).margin(0.06));
  CHECK(read.pixels[1] == Approx(0.0f).margin(0.06));
}

TEST_CASE("writing into a missing folder fails cleanly", "[image_io]") {
  TempDir dir;
  const fs::path missing = dir.path / "missing";
  const std::string exr = (missing / "render.exr").string();
  CHECK(errorMessage([&] { lancer::writeExr(rgbImage(1, 1, {1, 2, 3}), exr); }) ==
        exr + ": folder " + missing.string() + " does not exist");
  const std::string png = (missing / "render.png").string();
  CHECK(errorMessage([&] { lancer::writePreview(rgbImage(1, 1, {1, 2, 3}), png); }) ==
        png + ": folder " + missing.string() + " does not exist");
  CHECK(!fs::exists(missing));
  CHECK(dir.entries().empty());
}

TEST_CASE("a successful write leaves no temporary behind", "[image_io]") {
  TempDir dir;
  ImageChannels image = rgbImage(2, 2, {0, 0, 0, 1, 1, 1, 0.5f, 0.5f, 0.5f, 0.1f, 0.2f, 0.3f});
  lancer::writeExr(image, (dir.path / "a.exr").string());
  lancer::writePreview(image, (dir.path / "a.png").string());
  lancer::writePreview(image, (dir.path / "a.JPEG").string());
  lancer::writeRgbImage(image.pixels.data(), 2, 2, (dir.path / "b.hdr").string());
  lancer::writeRgbImage(image.pixels.data(), 2, 2, (dir.path / "b.exr").string());
  lancer::writeRgbImage(image.pixels.data(), 2, 2, (dir.path / "b.png").string());
  CHECK(dir.entries() ==
        std::set<std::string>{"a.exr", "a.png", "a.JPEG", "b.hdr", "b.exr", "b.png"});
  // Overwriting replaces the file whole.
  lancer::writeExr(rgbImage(1, 1, {7, 8, 9}), (dir.path / "a.exr").string());
  CHECK(lancer::readImage((dir.path / "a.exr").string()).pixels == std::vector<float>{7, 8, 9});
  CHECK(lancer::readImage((dir.path / "b.hdr").string()).pixels.size() == 12);
  CHECK(dir.entries().size() == 6);
}

TEST_CASE("an unknown view is an error naming the available views", "[image_io]") {
  TempDir dir;
  const std::string path = (dir.path / "p.png").string();
  lancer::writePreview(rgbImage(1, 1, {0.5f, 0.5f, 0.5f}), path, "raw");
  CHECK(errorMessage([&] { lancer::writePreview(rgbImage(1, 1, {1, 1, 1}), path, "filmic"); }) ==
        path + ": unknown view \"filmic\" (available views: standard, raw)");
  // The earlier file is untouched and nothing else appeared.
  CHECK(previewBytes(path) == std::vector<int>{128, 128, 128});
  CHECK(dir.entries() == std::set<std::string>{"p.png"});
}

TEST_CASE("bad inputs and extensions are errors", "[image_io]") {
  TempDir dir;
  const std::string tif = (dir.path / "x.tif").string();
  CHECK_THROWS_AS(lancer::writePreview(rgbImage(1, 1, {1, 1, 1}), tif), lancer::Error);
  float rgb[3] = {1, 1, 1};
  CHECK_THROWS_AS(lancer::writeRgbImage(rgb, 1, 1, tif), lancer::Error);
  const std::string exr = (dir.path / "x.exr").string();
  CHECK(errorMessage([&] { lancer::writeExr(rgbImage(2, 1, {1, 1, 1}), exr); }) ==
        exr + ": expected 6 pixel values (2x1 x 3 channels), got 3");
  ImageChannels dup = rgbImage(1, 1, {1, 1, 1});
  dup.channelNames = {"R", "R", "B"};
  CHECK_THROWS_AS(lancer::writeExr(dup, exr), lancer::Error);
  CHECK(dir.entries().empty());
  const std::string absent = (dir.path / "absent.exr").string();
  CHECK(errorMessage([&] { lancer::readImage(absent); }) == absent + ": file not found");
}

TEST_CASE("a missing OCIO config is an error naming its path", "[image_io]") {
  TempDir dir;
  const std::string config = (dir.path / "nope.ocio").string();
  {
    ScopedEnv env("LANCER_OCIO_CONFIG", config);
    std::string message =
        errorMessage([&] { lancer::writePreview(rgbImage(1, 1, {1, 1, 1}), "x.png"); });
    CHECK(message.rfind(config + ": ", 0) == 0);
  }
  {
    fs::path bad = dir.path / "bad.ocio";
    { std::ofstream(bad) << "ocio_profile_version: 2\nroles: {scene_linear: missing}\n"; }
    ScopedEnv env("LANCER_OCIO_CONFIG", bad.string());
    std::string message =
        errorMessage([&] { lancer::writePreview(rgbImage(1, 1, {1, 1, 1}), "x.png"); });
    CHECK(message.rfind(bad.string() + ": invalid OCIO config", 0) == 0);
  }
  CHECK(!fs::exists("x.png"));
}

TEST_CASE("isPreviewExtension", "[image_io]") {
  CHECK(lancer::isPreviewExtension("a.png"));
  CHECK(lancer::isPreviewExtension("dir.v2/a.JPG"));
  CHECK(lancer::isPreviewExtension("a.jpeg"));
  CHECK_FALSE(lancer::isPreviewExtension("a.exr"));
  CHECK_FALSE(lancer::isPreviewExtension("png"));
  CHECK_FALSE(lancer::isPreviewExtension("a.png.exr"));
}
