// maketx-style pre-conversion of image textures. The TextureSystem is fastest (and only
// filters properly) on tiled, MIP-mapped files, and it has no colour transform of its
// own (OIIO 2.4), so a file that is not tiled and MIP-mapped, or that is not in linear
// or raw, is converted once by OIIO's ImageBufAlgo::make_texture (what the maketx tool
// runs), colour conversion to linear through the OCIO config included, into a cache
// folder:
//
//   $LANCER_TEXTURE_CACHE, else $XDG_CACHE_HOME/lancer/textures, else ~/.cache/lancer/textures
//
// The cached file is named by a hash of (absolute path, size, modification time, colour
// space, wrap modes, the recipe's version): editing the source makes a new entry, and
// an entry is never rewritten in place. It is written to a temporary name in the same
// folder and renamed, so parallel renders converting the same file at once each see a
// complete file.
#pragma once
#include <OpenImageIO/typedesc.h>

#include <filesystem>
#include <string>

namespace lancer::textures {

// What the file's header says.
struct SourceImage {
  std::string path;  // absolute
  int width = 0, height = 0, channels = 0;
  OIIO::TypeDesc format;  // the pixel type stored in the file
  bool tiled = false, mipmapped = false;
  std::string colorSpace;  // its "oiio:ColorSpace" metadata, "" when absent
};

// Reads the header; throws std::runtime_error with OIIO's message if it cannot.
SourceImage inspectImage(const std::string& path);

struct Conversion {
  // Both empty: no colour conversion. Otherwise OCIO names in the config at configPath.
  std::string fromColorSpace, toColorSpace, configPath;
  std::string wrapModes;  // OIIO's "s,t" form, e.g. "periodic,clamp"
};

struct PreparedTexture {
  std::string file;        // what the TextureSystem reads
  bool converted = false;  // file is a cache entry
  bool reused = false;     // ... that an earlier build had made
};

// What of a conversion its result depends on (colour spaces, wrap modes, the OCIO config's
// path, size and date): part of the cache entry's name, and of the asset cache's key.
std::string conversionKey(const Conversion& conversion);

// The source itself when it is tiled, MIP-mapped and needs no colour conversion;
// otherwise the cache entry for it, made now if missing. Throws std::runtime_error.
PreparedTexture prepareTexture(const SourceImage& source, const Conversion& conversion);

// The cache folder (not created).
std::filesystem::path textureCacheDir();

}  // namespace lancer::textures
