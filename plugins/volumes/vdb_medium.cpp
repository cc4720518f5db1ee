// "vdb": a heterogeneous medium read from an OpenVDB file (smoke, clouds, fire).
//
//   "media": {"smoke": {"type": "vdb", "file": "data/plume.vdb", "density_grid": "density",
//                       "temperature_grid": "temperature", "scale": 4,
//                       "sigma_a": 0.1, "sigma_s": 0.9, "phase": {"type": "hg", "g": 0.4},
//                       "temperature_scale": 1, "blackbody_scale": 0.02,
//                       "transform": [{"scale": 0.01}]}}
//
// Keys: file (required), density_grid (default "density"), temperature_grid and
// emission_grid (optional, float grids), and the keys of every grid medium, documented
// with their maths in grid_medium.h: scale, sigma_a, sigma_s, phase, emission,
// temperature_scale, temperature_offset, blackbody_scale, transform, majorant,
// majorant_cell, shadow_tracking, integration, step.
//
// The grids are float grids with cubic voxels and a linear transform (OpenVDB's
// index-to-world map, then the medium's own transform); the density's background must be
// 0. A bad file, a missing grid, a grid of another type or non-cubic voxels are errors
// with the file and the key. Objects bound it as any medium: "interior": "smoke" on a
// "null" box around it, or camera.medium.
#include "core/geometry/mesh_data.h"  // readFileBytes
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "plugins/volumes/grid_medium.h"
#include "plugins/volumes/vdb_file.h"

namespace lancer {

namespace {

std::unique_ptr<Medium> makeVdbMedium(const Params& params, BuildContext& context) {
  std::vector<VdbGridRequest> requests{{params.string("density_grid", "density"), "density_grid"}};
  int temperatureIndex = -1, emissionIndex = -1;
  if (params.has("temperature_grid")) {
    temperatureIndex = int(requests.size());
    requests.push_back({params.string("temperature_grid"), "temperature_grid"});
  }
  if (params.has("emission_grid")) {
    emissionIndex = int(requests.size());
    requests.push_back({params.string("emission_grid"), "emission_grid"});
  }
  GridMediumOptions options = readGridMediumOptions(params);
  const std::string display = params.string("file");
  std::string bytes = context.readFile(
      params, "file", [&](const std::filesystem::path& p) { return readFileBytes(p.string(), display); });
  // The file's grids expand when read (OpenVDB compresses them): at least as much again as
  // the file is reserved before, the exact size after.
  context.reserveMemory(params, "file", bytes.size(), "OpenVDB file");
  std::vector<openvdb::FloatGrid::Ptr> grids;
  try {
    grids = readVdbGrids(bytes, display, requests);
  } catch (const VdbGridError& e) {
    params.fail(e.key, e.what());  // "media.smoke.density_grid: smoke.vdb: no grid 'dens' (...)"
  } catch (const Error& e) {
    params.fail("file", e.what());
  }
  bytes.clear();
  bytes.shrink_to_fit();
  uint64_t gridBytes = 0;
  for (const auto& g : grids) gridBytes += g->memUsage();
  context.reserveMemory(params, "file", gridBytes, "OpenVDB grids");
  VolumeGrids volume;
  volume.density = grids[0];
  if (temperatureIndex >= 0) volume.temperature = grids[temperatureIndex];
  if (emissionIndex >= 0) volume.emission = grids[emissionIndex];
  volume.source = "'" + display + "' grid '" + requests[0].name + "'";
  params.ignore("type");
  return makeGridMedium(std::move(volume), std::move(options), params, context);
}

}  // namespace

LANCER_REGISTER_TYPE(Medium, "vdb", makeVdbMedium);

}  // namespace lancer
