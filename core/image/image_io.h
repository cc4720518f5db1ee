// Image files in and out: the multi-channel float EXR a render produces, the 8-bit display
// preview beside it (through the shipped OCIO config), and a reader for tests and references.
// Every write is atomic: a target either keeps its old content or gets the complete new file.
#pragma once
#include <string>
#include <variant>
#include <vector>

namespace lancer {

struct ImageAttribute {
  std::string name;
  std::variant<int, float, std::string> value;
};

struct ImageChannels {
  int width = 0, height = 0;
  std::vector<std::string> channelNames;   // e.g. R,G,B,A,albedo.R,albedo.G,albedo.B,N.X,N.Y,N.Z,Z
  std::vector<float> pixels;               // interleaved, row-major from the top row,
                                           // width*height*channelNames.size()
  std::vector<ImageAttribute> attributes;  // written as metadata ("lancer:spp", "lancer:seed", ...)
};

// Writes a 32-bit float, zip-compressed EXR with the channels in the given order, the
// attributes, and Rec.709/D65 "chromaticities". The file is written to ".NAME.tmp-PID-N" in
// the same folder and renamed into place; on failure the temporary is removed and
// Error("PATH: message") is thrown. EXR itself stores channels sorted by name, so the order is
// also recorded in a "lancer:channels" attribute that readImage() uses to restore it.
void writeExr(const ImageChannels& image, const std::string& path);

// Writes an 8-bit display preview (PNG, or JPEG for .jpg/.jpeg; any other extension is an
// Error) from the first three channels (linear Rec.709 RGB) through the OCIO config's display
// "sRGB" and the given view ("standard" or "raw"), atomically as writeExr(). Non-finite input
// becomes 0; output is clamped to [0,1] and rounded to 8 bits.
void writePreview(const ImageChannels& image, const std::string& path,
                  const std::string& view = "standard");

// Writes H*W*3 interleaved linear RGB by extension: .exr/.hdr as linear floats, .png/.jpg/.jpeg
// as a "standard" preview. Backs the Python API's lancer.write_image.
void writeRgbImage(const float* rgb, int width, int height, const std::string& path);

// Reads the first subimage of anything OIIO can read into float channels, with its scalar
// int/float/string metadata as attributes.
ImageChannels readImage(const std::string& path);

// True if the extension is .png, .jpg or .jpeg (case-insensitive).
bool isPreviewExtension(const std::string& path);

}  // namespace lancer
