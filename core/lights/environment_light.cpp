#include "core/lights/environment_light.h"

#include <cmath>

#include "core/error.h"
#include "core/image/image_io.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/sampling/warps.h"

namespace lancer {

EnvironmentLight::EnvironmentLight(const Color& radiance) : constant_(radiance) {
  type = "environment";
  black_ = lancer::isBlack(radiance);
}

EnvironmentLight::EnvironmentLight(std::vector<Color> texels, int width, int height, float scale,
                                   double rotateDegrees)
    : texels_(std::move(texels)), width_(width), height_(height) {
  type = "environment";
  // Reduced modulo 360 in double first (fmod is exact): a float angle beyond float range is
  // Inf, whose sine and cosine are NaN, and NaN texel coordinates became out-of-range
  // indices (the crash of issue 11); a large finite float angle keeps no digit of its
  // fraction of a turn once turned into radians. Angles within a turn convert as before.
  float a = radians(float(std::fmod(rotateDegrees, 360.0)));
  cosRot_ = std::cos(a);
  sinRot_ = std::sin(a);
  std::vector<float> weight(texels_.size());
  for (int y = 0; y < height_; ++y) {
    float sinTheta = std::sin(kPi * (float(y) + 0.5f) / float(height_));
    for (int x = 0; x < width_; ++x) {
      Color& c = texels_[size_t(y) * width_ + x];
      c = max(c, Color(0.f)) * scale;  // negative texels (some HDR tools write them) are black
      if (!isFinite(c)) c = Color(0.f);
      weight[size_t(y) * width_ + x] = luminance(c) * sinTheta;
    }
  }
  distribution_ = Distribution2D(weight.data(), size_t(width_), size_t(height_));
  black_ = !(distribution_.integral() > 0);
}

// Local (image) frame = world turned by -rotate about +y.
Vec2f EnvironmentLight::uv(const Vec3f& d) const {
  float x = cosRot_ * d.x - sinRot_ * d.z, z = sinRot_ * d.x + cosRot_ * d.z;
  float u = std::atan2(x, -z) * (0.5f * kInvPi);
  if (u < 0) u += 1;
  float v = std::acos(std::clamp(d.y, -1.0f, 1.0f)) * kInvPi;
  return {u, v};
}

Vec3f EnvironmentLight::direction(Vec2f uv) const {
  float phi = 2 * kPi * uv.x, theta = kPi * uv.y;
  float sinTheta = std::sin(theta);
  Vec3f l{sinTheta * std::sin(phi), std::cos(theta), -sinTheta * std::cos(phi)};
  // Back to the world: turn by +rotate about +y.
  return {cosRot_ * l.x + sinRot_ * l.z, l.y, -sinRot_ * l.x + cosRot_ * l.z};
}

Color EnvironmentLight::eval(const Vec3f& d) const {
  if (texels_.empty()) return constant_;
  Vec2f t = uv(d);
  int x = std::min(width_ - 1, int(t.x * float(width_)));
  int y = std::min(height_ - 1, int(t.y * float(height_)));
  return texels_[size_t(y) * width_ + x];
}

float EnvironmentLight::pdf(const Vec3f& d) const {
  if (black_) return 0;
  if (texels_.empty()) return kUniformSpherePdf;
  Vec2f t = uv(d);
  float sinTheta = std::sin(kPi * t.y);
  if (sinTheta <= 0) return 0;
  return distribution_.pdf(t) / (2 * kPi * kPi * sinTheta);
}

bool EnvironmentLight::sampleDirection(Vec2f u, Vec3f& d, Color& radianceOverPdf, float& pdfOut) const {
  if (black_) return false;
  if (texels_.empty()) {
    d = squareToUniformSphere(u);
    pdfOut = kUniformSpherePdf;
    radianceOverPdf = constant_ / pdfOut;
    return true;
  }
  float pdfUv;
  Vec2f t = distribution_.sample(u, pdfUv);
  float sinTheta = std::sin(kPi * t.y);
  if (!(pdfUv > 0) || sinTheta <= 0) return false;
  d = direction(t);
  pdfOut = pdfUv / (2 * kPi * kPi * sinTheta);
  int x = std::min(width_ - 1, int(t.x * float(width_)));
  int y = std::min(height_ - 1, int(t.y * float(height_)));
  radianceOverPdf = texels_[size_t(y) * width_ + x] / pdfOut;
  return true;
}

std::vector<const EnvironmentLight*> environmentLights(const std::vector<std::unique_ptr<Light>>& lights) {
  std::vector<const EnvironmentLight*> out;
  for (const auto& l : lights)
    if (auto* e = dynamic_cast<const EnvironmentLight*>(l.get())) out.push_back(e);
  return out;
}

namespace {

std::unique_ptr<Light> makeEnvironment(const Params& params, BuildContext& context) {
  bool hasFile = params.has("file"), hasRadiance = params.has("radiance");
  if (hasFile == hasRadiance)
    params.fail(hasFile ? "radiance" : "", "an environment takes either file (a lat-long image) or radiance");
  float scale = float(params.nonNegative("scale", 1.0));
  double rotate = params.number("rotate", 0.0);
  std::unique_ptr<EnvironmentLight> light;
  if (hasRadiance) {
    light = std::make_unique<EnvironmentLight>(params.color("radiance") * scale);
  } else {
    std::shared_ptr<const ImageChannels> cached = context.readAsset<ImageChannels>(
        params, "file", "image", "",
        [&](const std::filesystem::path& resolved) { return readImage(resolved.string()); },
        [](const ImageChannels& i) { return vectorBytes(i.pixels); });
    const ImageChannels& image = *cached;
    size_t nc = image.channelNames.size();
    if (image.width < 1 || image.height < 1 || nc == 0)
      params.fail("file", params.string("file") + ": empty image");
    // R, G, B by name when present, else the first three channels (grey for one channel).
    int index[3] = {0, nc > 1 ? 1 : 0, nc > 2 ? 2 : 0};
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c)
      for (size_t k = 0; k < nc; ++k)
        if (image.channelNames[k] == names[c]) index[c] = int(k);
    std::vector<Color> texels(size_t(image.width) * image.height);
    for (size_t p = 0; p < texels.size(); ++p)
      for (int c = 0; c < 3; ++c) texels[p][c] = image.pixels[p * nc + size_t(index[c])];
    light = std::make_unique<EnvironmentLight>(std::move(texels), image.width, image.height, scale, rotate);
  }
  light->type = "environment";
  light->name = params.string("name", "");
  light->shadows = params.boolean("shadows", true);
  params.ignore("type");
  return light;
}

}  // namespace

LANCER_REGISTER_TYPE(Light, "environment", makeEnvironment);

}  // namespace lancer
