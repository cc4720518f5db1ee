// Turning a finished render into files: the EXR (R,G,B,A and the AOVs, with metadata),
// an optional display preview, and the JSON report. Each file appears whole or not at all.
#pragma once
#include <string>

#include "core/image/image_io.h"
#include "core/render/renderer.h"

namespace lancer {

struct OutputPaths {
  std::string image;    // .exr (all channels) or .png/.jpg (a preview only)
  std::string preview;  // optional second file: a .png/.jpg preview
  std::string report;   // default: the image path with ".report.json" for its extension
};

std::string defaultReportPath(const std::string& imagePath);
// The film as channels, with lancer's metadata attributes.
ImageChannels filmImage(const Scene& scene, const RenderResult& result);
// Writes the files; returns the seconds it took. The report includes that time.
double writeOutputs(const Scene& scene, const RenderResult& result, const OutputPaths& paths);

}  // namespace lancer
