// "image": an image file looked up through OpenImageIO's TextureSystem, MIP-mapped and
// filtered over the pixel footprint.
//
//   {"type": "image", "file": "wood.png", "colorspace": "sRGB", "wrap": "periodic",
//    "filter": "trilinear", "uv_scale": [2, 1], "uv_offset": [0, 0], "scale": 1,
//    "mapping": {"type": "planar", "transform": [...], "space": "object"}}
//
// Coordinates: s = u * uv_scale.u + uv_offset.u, t = 1 - (v * uv_scale.v + uv_offset.v)
// (OIIO's t runs down from the top row), so (u,v) = (0,0) is the bottom-left corner of
// the image and texel (i, j) from the top-left has its centre at
// u = (i + 0.5) / width, v = 1 - (j + 0.5) / height. The footprint's derivatives go
// through the same map. A zero footprint (after a diffuse bounce) is a point lookup of
// the finest level: bilinear, or closest for filter "closest".
//
// wrap (or wrap_u / wrap_v): periodic (default), clamp, black, mirror.
// filter: trilinear (default; two MIP levels), anisotropic (OIIO's elliptical MIP
//   filter, up to 32 probes along the footprint's long axis), bilinear (finest level
//   only, footprint ignored), closest (the nearest texel).
// colorspace: the file's colour space in the OCIO config (name, alias or role), converted
//   to lancer's linear Rec.709 once, when the file is pre-converted (texture_cache.h).
//   Default: the file's oiio:ColorSpace metadata if the config knows it ("Linear", as OIIO
//   tags EXR files, counts as linear), else sRGB for 8/16-bit integer data and linear for
//   float data. "raw" (data: height, normal, roughness maps) is never converted.
// Channels: 1 (grey, replicated), 2 (grey + alpha), 3 (RGB), 4 or more (RGBA; the rest
//   are ignored). evaluate() gives RGB x scale; evaluateScalar() the mean of evaluate()
//   (for a grey image its channel x the mean of scale); evaluateAlpha() the alpha channel
//   as stored (not scaled) when there is one, else evaluateScalar(). Alpha is straight:
//   the colour of an RGBA PNG is the surface colour, not colour x coverage.
// maxValue(): the per-channel maximum of the (converted) finest level x scale, from
//   ImageBufAlgo::computePixelStats at build time; every filter here weights texels
//   positively, so no lookup exceeds it.
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/strutil.h>
#include <OpenImageIO/texture.h>

#include <filesystem>
#include <stdexcept>

#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/textures/texture.h"
#include "plugins/textures/color_spaces.h"
#include "plugins/textures/projection.h"
#include "plugins/textures/texture_cache.h"
#include "plugins/textures/texture_system.h"

namespace lancer {

namespace {

using OIIO::TextureOpt;
using textures::textureSystem;
using textures::textureThreadInfo;

std::string oneLine(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text.empty() ? "unknown error" : text;
}

// OIIO names files by the path it was given (or not at all); messages name the file as
// the scene does: "textures.t.file: wood.png: Not a PNG file".
std::string withSceneName(std::string text, const std::string& path, const std::string& given) {
  bool named = false;
  for (size_t at = text.find(path); at != std::string::npos; at = text.find(path, at + given.size())) {
    text.replace(at, path.size(), given);
    named = true;
  }
  return oneLine(named ? text : given + ": " + text);
}

TextureOpt::Wrap wrapMode(const std::string& name) {
  if (name == "clamp") return TextureOpt::WrapClamp;
  if (name == "black") return TextureOpt::WrapBlack;
  if (name == "mirror") return TextureOpt::WrapMirror;
  return TextureOpt::WrapPeriodic;
}

// A number (both axes) or a pair.
Vec2f readPair(const Params& p, const std::string& key, Vec2f fallback, bool nonZero) {
  if (!p.has(key)) return fallback;
  Vec2f v;
  if (p.raw(key).is_number()) {
    float s = float(p.number(key));
    v = {s, s};
  } else {
    if (!p.raw(key).is_array() || p.raw(key).size() != 2)
      p.fail(key, "expected a number or two numbers, got " + describeJson(p.raw(key)));
    std::vector<double> n = p.numbers(key);
    v = {float(n[0]), float(n[1])};
  }
  if (nonZero && (v.x == 0 || v.y == 0))
    p.fail(key, "expected non-zero scales, got " + describeJson(p.raw(key)));
  return v;
}

// The colour space named by "colorspace", canonical in the OCIO config; "" when absent.
std::string givenColorSpace(const Params& p) {
  if (!p.has("colorspace")) return "";
  std::string given = p.string("colorspace");
  std::string name, known;
  try {
    name = textures::canonicalColorSpace(given);
    if (name.empty()) known = textures::colorSpaceList();
  } catch (const std::exception& e) {
    p.fail("colorspace", e.what());
  }
  if (name.empty()) p.fail("colorspace", "unknown colour space '" + given + "' (known: " + known + ")");
  return name;
}

// The colour space of a file that does not say it in the scene: its metadata when the
// config knows it, else by its data type. Notes the fallback.
std::string defaultColorSpace(const Params& p, const textures::SourceImage& source, BuildContext& context) {
  const std::string linear = textures::colorSpaces().linear;
  const std::string fallback =
      source.format.is_floating_point() ? linear : textures::canonicalColorSpace("sRGB");
  if (fallback.empty())  // a replacement config (LANCER_OCIO_CONFIG) without sRGB
    p.fail("colorspace",
           "the OCIO config has no 'sRGB' for this integer image: name its colour space (known: " +
               textures::colorSpaceList() + ")");
  const std::string& tagged = source.colorSpace;
  if (tagged.empty()) return fallback;
  if (std::string name = textures::canonicalColorSpace(tagged); !name.empty()) return name;
  if (OIIO::Strutil::iequals(tagged, "linear")) return linear;  // OIIO's tag of EXR files
  context.note(p.path() + ": the file's colour space '" + tagged + "' is not in the OCIO config; read as " +
               fallback);
  return fallback;
}

// What a texture's file gives, once per process (core/plugin/asset_cache.h).
struct Preparation {
  textures::PreparedTexture prepared;
  std::vector<float> maximum;  // per channel, over the finest level
};

class ImageTexture final : public Texture {
 public:
  ImageTexture(const Params& p, BuildContext& context) {
    const std::string given = p.string("file");
    const std::string path =
        std::filesystem::absolute(context.resolveFile(p, "file")).lexically_normal().string();
    const std::string wrap = p.choice("wrap", {"periodic", "clamp", "black", "mirror"}, "periodic");
    const std::string wrapU = p.choice("wrap_u", {"periodic", "clamp", "black", "mirror"}, wrap);
    const std::string wrapV = p.choice("wrap_v", {"periodic", "clamp", "black", "mirror"}, wrap);
    const std::string filter =
        p.choice("filter", {"trilinear", "anisotropic", "bilinear", "closest"}, "trilinear");
    uvScale_ = readPair(p, "uv_scale", {1, 1}, true);
    uvOffset_ = readPair(p, "uv_offset", {0, 0}, false);
    scale_ = p.color("scale", Color(1.0f));
    projection_ = textures::Projection::read(p, "mapping");
    try {
      textures::colorSpaces();  // the OCIO config loads (once), or the scene fails here
    } catch (const std::exception& e) {
      p.fail("", e.what());
    }
    std::string space = givenColorSpace(p);

    textures::SourceImage source;
    try {
      source = textures::inspectImage(path);
    } catch (const std::exception& e) {
      p.fail("file", withSceneName(e.what(), path, given));
    }
    if (space.empty()) space = defaultColorSpace(p, source, context);
    textures::Conversion conversion;
    conversion.wrapModes = wrapU + "," + wrapV;
    if (!textures::isDataColorSpace(space) && space != textures::colorSpaces().linear) {
      conversion.fromColorSpace = space;
      conversion.toColorSpace = textures::colorSpaces().linear;
      conversion.configPath = textures::colorSpaces().configPath;
    }
    // An untiled, unmipmapped or colour-converted image is converted in memory first (the
    // source in float and its MIP levels, 4/3 of it): reserve that before OIIO allocates it,
    // so that a tiny file announcing a huge image fails here with the budget's message.
    if (!(source.tiled && source.mipmapped && conversion.fromColorSpace.empty())) {
      uint64_t pixels = uint64_t(source.width) * uint64_t(source.height);
      uint64_t bytes = pixels * uint64_t(std::max(source.channels, 1)) * sizeof(float) * 7 / 3;
      context.reserveMemory(p, "file", bytes,
                            "converting the texture '" + given + "' (" + std::to_string(source.width) +
                                " x " + std::to_string(source.height) + ")");
    }
    // The preparation (a converted file, made once into the disk cache) and the data's
    // maximum, computed through the system's own cache (tiles, bounded memory), which also
    // warms it with the finest level: both kept in the AssetCache, so that the next scene
    // of this process naming the same unchanged file reads neither again.
    OIIO::TextureSystem& ts = textureSystem();
    ts_ = &ts;
    std::shared_ptr<const Preparation> prep = context.readAsset<Preparation>(
        p, "file", "texture",
        textures::conversionKey(conversion) + '\n' + textures::textureCacheDir().string(),
        [&](const std::filesystem::path&) {
          Preparation out;
          try {
            out.prepared = textures::prepareTexture(source, conversion);
          } catch (const std::exception& e) {
            throw Error(withSceneName(e.what(), path, given));
          }
          OIIO::ImageBuf finest(out.prepared.file, 0, 0, ts.imagecache());
          OIIO::ImageBufAlgo::PixelStats stats = OIIO::ImageBufAlgo::computePixelStats(finest);
          if (stats.max.empty()) throw Error(withSceneName(finest.geterror(), path, given));
          out.maximum = stats.max;
          return out;
        },
        [](const Preparation& t) { return sizeof(Preparation) + t.prepared.file.size(); });
    textures::PreparedTexture prepared = prep->prepared;
    std::error_code gone;
    if (prepared.converted && !std::filesystem::exists(prepared.file, gone)) {
      // The converted file was removed from the disk cache since: made again.
      try {
        prepared = textures::prepareTexture(source, conversion);
      } catch (const std::exception& e) {
        p.fail("file", withSceneName(e.what(), path, given));
      }
    }

    OIIO::TextureSystem::Perthread* info = textureThreadInfo();
    const OIIO::ustring file(prepared.file);
    // A file used in place may have changed since this process last read it.
    if (!prepared.converted) ts.invalidate(file, /*force=*/false);
    handle_ = ts.get_texture_handle(file, info);
    int channels = 0;
    if (!handle_ ||
        !ts.get_texture_info(handle_, info, 0, OIIO::ustring("channels"), OIIO::TypeInt, &channels))
      p.fail("file", withSceneName(ts.geterror(), path, given));
    channels_ = channels;
    auto top = [&](int c) {
      return std::max(0.0f, prep->maximum[std::min(size_t(c), prep->maximum.size() - 1)]);
    };
    Color peak = channels_ >= 3 ? Color(top(0), top(1), top(2)) : Color(top(0));
    max_ = peak * scale_;

    opt_.swrap = wrapMode(wrapU);
    opt_.twrap = wrapMode(wrapV);
    opt_.interpmode = filter == "closest" ? TextureOpt::InterpClosest : TextureOpt::InterpBilinear;
    opt_.mipmode = filter == "trilinear"     ? TextureOpt::MipModeTrilinear
                   : filter == "anisotropic" ? TextureOpt::MipModeAniso
                                             : TextureOpt::MipModeNoMIP;
    filtered_ = filter == "trilinear" || filter == "anisotropic";
    const bool converted = !prepared.reused && !context.assets().back().reused;  // by this scene
    if (prepared.converted)
      context.note(p.path() + ": " + given + (converted ? " converted into" : " read from") +
                   " the texture cache (" + prepared.file + ")");
  }

  Color evaluate(const TextureQuery& q) const override {
    float v[4] = {0, 0, 0, 0};
    const int n = channels_ >= 3 ? 3 : 1;
    lookup(q, 0, n, v);
    return (n == 3 ? Color(v[0], v[1], v[2]) : Color(v[0])) * scale_;
  }

  float evaluateScalar(const TextureQuery& q) const override {
    if (channels_ < 3) {
      float v = 0;
      lookup(q, 0, 1, &v);
      return v * (scale_.x + scale_.y + scale_.z) * (1.0f / 3.0f);
    }
    Color c = evaluate(q);
    return (c.x + c.y + c.z) * (1.0f / 3.0f);
  }

  float evaluateAlpha(const TextureQuery& q) const override {
    const int alpha = channels_ == 2 ? 1 : (channels_ >= 4 ? 3 : -1);
    if (alpha < 0) return evaluateScalar(q);
    float a = 1;
    lookup(q, alpha, 1, &a);
    return a;
  }

  Color maxValue() const override { return max_; }
  bool usesFootprint() const override { return filtered_; }

 private:
  void lookup(const TextureQuery& q, int firstChannel, int count, float* out) const {
    textures::MappedUv m = projection_.map(q);
    const float s = m.uv.x * uvScale_.x + uvOffset_.x;
    const float t = 1.0f - (m.uv.y * uvScale_.y + uvOffset_.y);
    const float dsdx = m.dudx * uvScale_.x, dsdy = m.dudy * uvScale_.x;
    const float dtdx = -m.dvdx * uvScale_.y, dtdy = -m.dvdy * uvScale_.y;
    TextureOpt opt = opt_;  // per call: the system takes it by non-const reference
    opt.firstchannel = firstChannel;
    if (dsdx == 0 && dtdx == 0 && dsdy == 0 && dtdy == 0) opt.mipmode = TextureOpt::MipModeNoMIP;
    ts_->texture(handle_, textureThreadInfo(), opt, s, t, dsdx, dtdx, dsdy, dtdy, count, out);
  }

  OIIO::TextureSystem* ts_ = nullptr;
  OIIO::TextureSystem::TextureHandle* handle_ = nullptr;
  TextureOpt opt_;
  int channels_ = 0;
  bool filtered_ = true;
  Vec2f uvScale_{1, 1}, uvOffset_{0, 0};
  Color scale_{1.0f}, max_{1.0f};
  textures::Projection projection_;
};

}  // namespace

LANCER_REGISTER_TYPE(Texture, "image",
                     [](const Params& p, BuildContext& context) -> std::unique_ptr<Texture> {
                       return std::make_unique<ImageTexture>(p, context);
                     });

}  // namespace lancer
