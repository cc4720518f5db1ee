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
// Refuses (Error "PATH: message") output paths that writing would fail on: a folder that
// does not exist, a preview that is not .png/.jpg. Checked before rendering and before
// writing, so that a bad path never leaves some of the files behind.
void checkOutputPaths(const OutputPaths& paths);
// Writes the files; returns the seconds it took. The report includes that time.
double writeOutputs(const Scene& scene, const RenderResult& result, const OutputPaths& paths);

}  // namespace lancer
