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
  // The grids expand when read (OpenVDB compresses them, and lancer's scenes save half
  // floats): kExpansion times the file is reserved before reading, the rest of their
  // exact size after. A file that expands far more (a compressed run of constant leaves)
  // is caught after reading, not before: OpenVDB's stream reader gives no sizes first.
  constexpr uint64_t kExpansion = 4;
  std::error_code ec;
  const uint64_t fileBytes = std::filesystem::file_size(context.resolveFile(params, "file"), ec);
  const uint64_t estimate = ec ? 0 : kExpansion * fileBytes;
  context.reserveMemory(params, "file", estimate, "OpenVDB grids (estimated from the file's size)");
  std::string variant;
  for (const VdbGridRequest& r : requests) variant += std::to_string(r.name.size()) + ':' + r.name + ';';
  // Grids are shared read-only (ConstPtr): a later scene naming the same grids of the same
  // unchanged file reuses them (core/plugin/asset_cache.h).
  // Their memory is measured once, when read (memUsage walks every tree).
  struct Grids {
    std::vector<openvdb::FloatGrid::ConstPtr> grids;
    uint64_t bytes = 0;
  };
  std::shared_ptr<const Grids> read = context.readAsset<Grids>(
      params, "file", "vdb grids", variant,
      [&](const std::filesystem::path& p) {
        Grids out;
        for (auto& grid : readVdbGrids(readFileBytes(p.string(), display), display, requests)) {
          out.bytes += grid->memUsage();
          out.grids.push_back(grid);
        }
        return out;
      },
      [](const Grids& g) { return g.bytes; });
  const auto& grids = read->grids;
  if (read->bytes > estimate) context.reserveMemory(params, "file", read->bytes - estimate, "OpenVDB grids");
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
