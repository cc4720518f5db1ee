#include "plugins/textures/texture_cache.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "core/passes/pass_cache.h"

namespace lancer::textures {

namespace {

namespace fs = std::filesystem;

// Part of every cache key: bump it when the conversion below changes what it writes.
constexpr const char* kRecipe = "lancer-tx-1";

// FNV-1a, 64 bits: stable across runs, builds and machines (std::hash is not).
uint64_t fnv1a(const std::string& text) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex(uint64_t v) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(v));
  return buffer;
}

// The pixel type of the converted file. A colour conversion produces linear values that
// 8 bits would band: 8-bit sources become half (11 significant bits, what maketx -d half
// gives), deeper integer sources float; float data keeps its type. Without a colour
// conversion the stored type is kept (raw 8-bit data stays exact).
OIIO::TypeDesc outputFormat(const SourceImage& source, bool colorConvert) {
  OIIO::TypeDesc f = source.format;
  if (f.basetype == OIIO::TypeDesc::DOUBLE) return OIIO::TypeDesc::FLOAT;
  if (!colorConvert) return OIIO::TypeDesc::UNKNOWN;  // as the input
  if (f.basetype == OIIO::TypeDesc::HALF || f.basetype == OIIO::TypeDesc::FLOAT) return f;
  if (f.basetype == OIIO::TypeDesc::UINT8 || f.basetype == OIIO::TypeDesc::INT8) return OIIO::TypeDesc::HALF;
  return OIIO::TypeDesc::FLOAT;
}

bool readableTexture(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return false;
  auto in = OIIO::ImageInput::open(file.string());
  if (!in) {
    OIIO::geterror();  // clear it
    return false;
  }
  bool ok = in->spec().tile_width > 0;
  in->close();
  return ok;
}

void convert(const SourceImage& source, const Conversion& conversion, const std::string& out) {
  const bool colorConvert = !conversion.fromColorSpace.empty();
  OIIO::ImageSpec config;
  config.format = outputFormat(source, colorConvert);
  config.attribute("maketx:fileformatname", "tiff");
  config.attribute("tiff:half", 1);  // TIFF writes half only when asked
  config.attribute("wrapmodes", conversion.wrapModes);
  config.attribute("maketx:hash", 0);  // no SHA-1 of the pixels: the cache key names the entry
  if (colorConvert) {
    config.attribute("maketx:incolorspace", conversion.fromColorSpace);
    config.attribute("maketx:outcolorspace", conversion.toColorSpace);
    config.attribute("maketx:colorconfig", conversion.configPath);
  }
  // Values as stored: straight (unassociated) alpha stays straight, so an RGBA PNG's
  // colour is the surface colour, not colour x coverage. (make_texture's own
  // "maketx:ignore_unassoc" does not reach the reader in OIIO 2.4, so the source is read
  // here, whole and in its own pixel type, as maketx itself reads files below 1 GB.)
  OIIO::ImageSpec readConfig;
  readConfig.attribute("oiio:UnassociatedAlpha", 1);
  OIIO::ImageBuf image(source.path, 0, 0, nullptr, &readConfig);
  if (!image.read(0, 0, /*force=*/true)) throw std::runtime_error(image.geterror());
  if (colorConvert && source.channels == 2) {
    // OIIO converts the first three channels as RGB, which would treat a grey+alpha
    // image's alpha as green: expand it to RGBA (Y, Y, Y, A) first.
    const int order[4] = {0, 0, 0, 1};
    const std::string names[4] = {"R", "G", "B", "A"};
    OIIO::ImageBuf rgba = OIIO::ImageBufAlgo::channels(image, 4, order, {}, names);
    if (rgba.has_error()) throw std::runtime_error(rgba.geterror());
    rgba.specmod().alpha_channel = 3;
    image = std::move(rgba);
  }
  std::ostringstream log;
  bool ok = OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, image, out, config, &log);
  if (!ok) {
    std::string message = OIIO::geterror();
    throw std::runtime_error(message.empty() ? "cannot convert to a texture: " + log.str() : message);
  }
}

}  // namespace

SourceImage inspectImage(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error(OIIO::geterror());
  SourceImage s;
  s.path = path;
  const OIIO::ImageSpec& spec = in->spec();
  s.width = spec.width;
  s.height = spec.height;
  s.channels = spec.nchannels;
  s.format = spec.format;
  s.tiled = spec.tile_width > 0;
  s.colorSpace = spec.get_string_attribute("oiio:ColorSpace");
  s.mipmapped = in->seek_subimage(0, 1);
  in->close();
  OIIO::geterror();  // a failed seek leaves a message behind
  if (s.width <= 0 || s.height <= 0) throw std::runtime_error("image has no pixels");
  if (spec.depth > 1) throw std::runtime_error("volume images are not textures");
  return s;
}

// $LANCER_TEXTURE_CACHE, else textures/ in lancer's cache folder (core/passes/pass_cache.h).
fs::path textureCacheDir() {
  if (const char* dir = std::getenv("LANCER_TEXTURE_CACHE"); dir && *dir) return dir;
  return cacheDir() / "textures";
}

std::string conversionKey(const Conversion& conversion) {
  const bool colorConvert = !conversion.fromColorSpace.empty();
  std::ostringstream key;
  key << (colorConvert ? conversion.fromColorSpace + " -> " + conversion.toColorSpace : "as stored") << '\n'
      << conversion.wrapModes;
  if (colorConvert) {
    // The conversion depends on the OCIO config too: its path, size and date.
    std::error_code configError;
    const uintmax_t configSize = fs::file_size(conversion.configPath, configError);
    const auto configTime = fs::last_write_time(conversion.configPath, configError);
    key << '\n'
        << conversion.configPath << '\n'
        << (configError ? 0 : configSize) << '\n'
        << (configError ? 0 : configTime.time_since_epoch().count());
  }
  return key.str();
}

PreparedTexture prepareTexture(const SourceImage& source, const Conversion& conversion) {
  const bool colorConvert = !conversion.fromColorSpace.empty();
  if (source.tiled && source.mipmapped && !colorConvert) return {source.path, false, false};

  std::error_code ec;
  const uintmax_t size = fs::file_size(source.path, ec);
  if (ec) throw std::runtime_error("cannot read the file size: " + ec.message());
  const auto mtime = fs::last_write_time(source.path, ec);
  if (ec) throw std::runtime_error("cannot read the modification time: " + ec.message());
  std::ostringstream key;
  key << kRecipe << '\n'
      << source.path << '\n'
      << size << '\n'
      << mtime.time_since_epoch().count() << '\n'
      << conversionKey(conversion);
  const std::string name = hex(fnv1a(key.str()));

  const fs::path dir = textureCacheDir();
  const fs::path target = dir / (name + ".tx");
  if (readableTexture(target)) return {target.string(), true, true};

  fs::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error("cannot create the texture cache folder " + dir.string() + ": " + ec.message());
  // PID plus a counter: unique across processes and across threads of this one.
  static std::atomic<unsigned> counter{0};
  const fs::path tmp =
      dir / ("." + name + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".tx");
  try {
    convert(source, conversion, tmp.string());
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    const std::string why = ec.message();  // before remove() overwrites ec
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot move the converted texture into " + target.string() + ": " + why);
  }
  return {target.string(), true, false};
}

}  // namespace lancer::textures
