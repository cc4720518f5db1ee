#include "core/image/image_io.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/error.h"
#include "core/paths.h"

namespace lancer {
namespace {

namespace fs = std::filesystem;
namespace OCIO = OCIO_NAMESPACE;

// Records the written channel order, which EXR itself does not keep (it sorts by name).
constexpr const char* kChannelOrderAttribute = "lancer:channels";
constexpr const char* kDisplay = "sRGB";

// Library messages can span lines; a lancer error is one line.
std::string oneLine(std::string text) {
  std::string out;
  for (char c : text) {
    if (c == '\n' || c == '\r') {
      if (!out.empty() && out.back() != ' ') out += "; ";
    } else {
      out += c;
    }
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
  return out.empty() ? "unknown error" : out;
}

std::string replaceAll(std::string text, const std::string& from, const std::string& to) {
  if (from.empty()) return text;
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

// Runs write(tmpPath) against a temporary beside the target, then renames it into place, so a
// reader (or a crash) never sees a half-written target. Any failure removes the temporary and
// becomes Error("PATH: message"); the write callback throws plain messages without the path.
template <class Write>
void writeAtomically(const std::string& path, Write&& write) {
  const fs::path target(path);
  if (target.filename().empty()) throw Error(path + ": not a file name");
  const fs::path dir = target.parent_path();
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw Error(path + ": is a folder, not a file");
  if (!dir.empty() && !fs::is_directory(dir, ec)) {
    bool exists = fs::exists(dir, ec);
    throw Error(path + ": folder " + dir.string() +
                (exists ? " is not a folder" : " does not exist"));
  }
  // PID plus a counter: unique across processes and across threads of this one.
  static std::atomic<unsigned> counter{0};
  const fs::path tmp = dir / ("." + target.filename().string() + ".tmp-" +
                              std::to_string(::getpid()) + "-" + std::to_string(counter++));
  auto fail = [&](const std::string& message) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    // Name the file the user asked for, not our temporary.
    throw Error(path + ": " + oneLine(replaceAll(message, tmp.string(), path)));
  };
  try {
    write(tmp.string());
  } catch (const std::exception& e) {
    fail(e.what());
  } catch (...) {
    fail("unknown error while writing");
  }
  fs::rename(tmp, target, ec);
  if (ec) fail("cannot move the finished file into place: " + ec.message());
}

// Opens, writes and closes one image through OIIO; throws the OIIO message on failure.
void writeWithOiio(const std::string& format, const std::string& file, const OIIO::ImageSpec& spec,
                   OIIO::TypeDesc dataType, const void* data) {
  auto out = OIIO::ImageOutput::create(format);
  if (!out) throw std::runtime_error("cannot create a " + format + " writer: " + OIIO::geterror());
  if (!out->open(file, spec)) throw std::runtime_error(out->geterror());
  if (!out->write_image(dataType, data)) {
    std::string message = out->geterror();
    out->close();
    throw std::runtime_error(message);
  }
  if (!out->close()) throw std::runtime_error(out->geterror());
}

void addAttributes(OIIO::ImageSpec& spec, const std::vector<ImageAttribute>& attributes) {
  for (const ImageAttribute& a : attributes) {
    if (a.name == kChannelOrderAttribute) continue;  // reserved, written by writeExr
    std::visit([&](const auto& v) { spec.attribute(a.name, v); }, a.value);
  }
}

void checkPixelCount(const std::string& path, int width, int height, size_t channels,
                     size_t values) {
  if (width <= 0 || height <= 0)
    throw Error(path + ": image has no pixels (" + std::to_string(width) + "x" +
                std::to_string(height) + ")");
  const size_t expected = size_t(width) * size_t(height) * channels;
  if (values != expected)
    throw Error(path + ": expected " + std::to_string(expected) + " pixel values (" +
                std::to_string(width) + "x" + std::to_string(height) + " x " +
                std::to_string(channels) + " channels), got " + std::to_string(values));
}

// The loaded config and one CPU processor per view, kept so repeated previews (progressive
// renders write one per pass) skip parsing and optimising. Reloaded if the config path changes.
struct DisplayCache {
  std::mutex mutex;
  std::string configPath;
  OCIO::ConstConfigRcPtr config;
  std::map<std::string, OCIO::ConstCPUProcessorRcPtr> processors;
};

OCIO::ConstCPUProcessorRcPtr displayProcessor(const std::string& view, const std::string& path) {
  static DisplayCache cache;
  std::lock_guard<std::mutex> lock(cache.mutex);
  const std::string configPath = ocioConfigPath().string();
  if (!cache.config || cache.configPath != configPath) {
    cache.config.reset();
    cache.processors.clear();
    std::error_code ec;
    if (!fs::is_regular_file(configPath, ec))
      throw Error(configPath + ": OCIO config not found (set LANCER_OCIO_CONFIG to override)");
    try {
      auto config = OCIO::Config::CreateFromFile(configPath.c_str());
      config->validate();
      cache.config = config;
      cache.configPath = configPath;
    } catch (const OCIO::Exception& e) {
      throw Error(configPath + ": invalid OCIO config: " + oneLine(e.what()));
    }
  }
  if (auto it = cache.processors.find(view); it != cache.processors.end()) return it->second;

  const OCIO::ConstConfigRcPtr& config = cache.config;
  bool hasDisplay = false;
  for (int i = 0; i < config->getNumDisplays(); ++i)
    hasDisplay = hasDisplay || std::string(config->getDisplay(i)) == kDisplay;
  if (!hasDisplay)
    throw Error(cache.configPath + ": OCIO config has no display \"" + kDisplay + "\"");
  std::vector<std::string> views;
  for (int i = 0; i < config->getNumViews(kDisplay); ++i)
    views.push_back(config->getView(kDisplay, i));
  if (std::find(views.begin(), views.end(), view) == views.end()) {
    std::string list;
    for (const std::string& v : views) list += (list.empty() ? "" : ", ") + v;
    throw Error(path + ": unknown view \"" + view + "\" (available views: " + list + ")");
  }
  try {
    auto processor = config->getProcessor(OCIO::ROLE_SCENE_LINEAR, kDisplay, view.c_str(),
                                          OCIO::TRANSFORM_DIR_FORWARD);
    auto cpu = processor->getDefaultCPUProcessor();
    cache.processors.emplace(view, cpu);
    return cpu;
  } catch (const OCIO::Exception& e) {
    throw Error(cache.configPath + ": view \"" + view + "\": " + oneLine(e.what()));
  }
}

// Applies the display transform and quantises: the 8-bit RGB bytes of the preview.
std::vector<uint8_t> displayBytes(const float* pixels, int width, int height, size_t stride,
                                  const std::string& view, const std::string& path) {
  OCIO::ConstCPUProcessorRcPtr cpu = displayProcessor(view, path);
  const size_t count = size_t(width) * size_t(height);
  std::vector<float> rgb(count * 3);
  for (size_t i = 0; i < count; ++i)
    for (size_t c = 0; c < 3; ++c) {
      float v = pixels[i * stride + c];
      rgb[i * 3 + c] = std::isfinite(v) ? v : 0.0f;  // NaN/Inf have no display value
    }
  try {
    OCIO::PackedImageDesc desc(rgb.data(), width, height, 3);
    cpu->apply(desc);
  } catch (const OCIO::Exception& e) {
    throw Error(path + ": display transform failed: " + oneLine(e.what()));
  }
  std::vector<uint8_t> bytes(rgb.size());
  for (size_t i = 0; i < rgb.size(); ++i) {
    float v = rgb[i];
    v = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f;  // also maps NaN to 0
    bytes[i] = static_cast<uint8_t>(std::lround(v * 255.0f));
  }
  return bytes;
}

std::string previewFormat(const std::string& path) {
  const std::string ext = lowercaseExtension(path);
  if (ext == ".png") return "png";
  if (ext == ".jpg" || ext == ".jpeg") return "jpeg";
  throw Error(path + ": unsupported preview format \"" + ext + "\" (expected .png, .jpg or .jpeg)");
}

void writePreviewPixels(const float* pixels, int width, int height, size_t stride,
                        const std::vector<ImageAttribute>& attributes, const std::string& path,
                        const std::string& view) {
  const std::string format = previewFormat(path);
  std::vector<uint8_t> bytes = displayBytes(pixels, width, height, stride, view, path);
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
  addAttributes(spec, attributes);
  // Tags the file (PNG sRGB chunk); the raw view carries data, so it is left untagged.
  if (view == "standard") spec.attribute("oiio:ColorSpace", "sRGB");
  if (format == "jpeg") {
    spec.attribute("compression", "jpeg:95");
    spec.attribute("jpeg:subsampling", "4:4:4");  // keep chroma of thin lines and noise
  }
  writeAtomically(path, [&](const std::string& tmp) {
    writeWithOiio(format, tmp, spec, OIIO::TypeDesc::UINT8, bytes.data());
  });
}

}  // namespace

void writeExr(const ImageChannels& image, const std::string& path) {
  const size_t channels = image.channelNames.size();
  if (channels == 0) throw Error(path + ": image has no channels");
  std::set<std::string> unique;
  for (const std::string& name : image.channelNames) {
    if (name.empty()) throw Error(path + ": empty channel name");
    if (!unique.insert(name).second) throw Error(path + ": duplicate channel \"" + name + "\"");
  }
  checkPixelCount(path, image.width, image.height, channels, image.pixels.size());

  OIIO::ImageSpec spec(image.width, image.height, int(channels), OIIO::TypeDesc::FLOAT);
  spec.channelnames = image.channelNames;
  spec.alpha_channel = -1;
  spec.z_channel = -1;
  for (size_t c = 0; c < channels; ++c) {
    if (image.channelNames[c] == "A") spec.alpha_channel = int(c);
    if (image.channelNames[c] == "Z") spec.z_channel = int(c);
  }
  addAttributes(spec, image.attributes);
  std::string order;
  for (const std::string& name : image.channelNames) order += (order.empty() ? "" : ",") + name;
  spec.attribute(kChannelOrderAttribute, order);
  spec.attribute("compression", "zip");
  // Rec.709 primaries and D65 white: red xy, green xy, blue xy, white xy.
  const float chromaticities[8] = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};
  spec.attribute("chromaticities", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8), chromaticities);

  writeAtomically(path, [&](const std::string& tmp) {
    writeWithOiio("openexr", tmp, spec, OIIO::TypeDesc::FLOAT, image.pixels.data());
  });
}

void writePreview(const ImageChannels& image, const std::string& path, const std::string& view) {
  const size_t channels = image.channelNames.size();
  if (channels < 3)
    throw Error(path + ": a preview needs RGB channels, the image has " + std::to_string(channels));
  checkPixelCount(path, image.width, image.height, channels, image.pixels.size());
  writePreviewPixels(image.pixels.data(), image.width, image.height, channels, image.attributes,
                     path, view);
}

void writeRgbImage(const float* rgb, int width, int height, const std::string& path) {
  if (width <= 0 || height <= 0 || !rgb)
    throw Error(path + ": image has no pixels (" + std::to_string(width) + "x" +
                std::to_string(height) + ")");
  const std::string ext = lowercaseExtension(path);
  if (isPreviewExtension(path)) {
    writePreviewPixels(rgb, width, height, 3, {}, path, "standard");
  } else if (ext == ".exr") {
    ImageChannels image;
    image.width = width;
    image.height = height;
    image.channelNames = {"R", "G", "B"};
    image.pixels.assign(rgb, rgb + size_t(width) * size_t(height) * 3);
    writeExr(image, path);
  } else if (ext == ".hdr") {
    OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::FLOAT);
    writeAtomically(path, [&](const std::string& tmp) {
      writeWithOiio("hdr", tmp, spec, OIIO::TypeDesc::FLOAT, rgb);
    });
  } else {
    throw Error(path + ": unsupported image format \"" + ext +
                "\" (expected .exr, .hdr, .png, .jpg or .jpeg)");
  }
}

ImageChannels readImage(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path + ": file not found");
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw Error(path + ": " + oneLine(replaceAll(OIIO::geterror(), path + ": ", "")));
  const OIIO::ImageSpec& spec = in->spec();
  ImageChannels image;
  image.width = spec.width;
  image.height = spec.height;
  image.channelNames = spec.channelnames;
  image.pixels.resize(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data()))
    throw Error(path + ": " + oneLine(in->geterror()));

  std::string order;
  for (const OIIO::ParamValue& p : spec.extra_attribs) {
    const std::string name = p.name().string();
    if (p.nvalues() != 1) continue;  // arrays (chromaticities, matrices) have no variant slot
    if (p.type() == OIIO::TypeString) {
      if (name == kChannelOrderAttribute)
        order = p.get_string();
      else
        image.attributes.push_back({name, p.get_string()});
    } else if (p.type() == OIIO::TypeInt) {
      image.attributes.push_back({name, p.get_int()});
    } else if (p.type() == OIIO::TypeFloat) {
      image.attributes.push_back({name, p.get_float()});
    }
  }
  in->close();

  // Restore the writer's channel order when it is a permutation of what OIIO returned.
  if (!order.empty()) {
    std::vector<std::string> wanted;
    std::stringstream list(order);
    for (std::string name; std::getline(list, name, ',');) wanted.push_back(name);
    std::vector<size_t> source;
    for (const std::string& name : wanted) {
      auto it = std::find(image.channelNames.begin(), image.channelNames.end(), name);
      if (it == image.channelNames.end()) break;
      source.push_back(size_t(it - image.channelNames.begin()));
    }
    const size_t n = image.channelNames.size();
    if (wanted.size() == n && source.size() == n &&
        std::set<size_t>(source.begin(), source.end()).size() == n) {
      std::vector<float> reordered(image.pixels.size());
      for (size_t px = 0; px < image.pixels.size() / n; ++px)
        for (size_t c = 0; c < n; ++c) reordered[px * n + c] = image.pixels[px * n + source[c]];
      image.pixels = std::move(reordered);
      image.channelNames = std::move(wanted);
    }
  }
  return image;
}

bool isPreviewExtension(const std::string& path) {
  const std::string ext = lowercaseExtension(path);
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

}  // namespace lancer
