// GridMedium: a heterogeneous medium whose coefficients come from OpenVDB float grids
// (the `vdb` medium reads them from a file; the `particles` medium rasterizes them from a
// Reeves particle system). Both share the keys below, read by readGridMediumOptions:
//
//   "scale": 5,                      density multiplier (>= 0; default 1)
//   "sigma_a": 0.2, "sigma_s": 0.8,  per unit density, number or RGB (default 0 and 1)
//   "phase": {"type": "hg", "g": 0.3},
//   "emission": [1, 0.5, 0.2],       radiance Le per unit of the emission grid (default 1)
//   "temperature_scale": 1000,       kelvin per unit of the temperature grid (default 1)
//   "temperature_offset": 0,         kelvin added after the scale (default 0)
//   "blackbody_scale": 1,            Le = blackbody_scale * blackbodyRadiance(T) (blackbody.h)
//   "transform": [...],              placed in the scene after the grid's own index-to-world map
//   "majorant": "auto" | "grid" | "global", per-cell majorants walked by DDA, or one for the
//                                    whole grid; auto (default) picks by kAutoGlobalAbove
//   "majorant_cell": 8,              edge of a majorant cell, in voxels (an accuracy/cost knob)
//   "shadow_tracking": "residual_ratio" | "ratio",
//   "integration": "tracking" | "ray_march",  unbiased null-collision tracking, or the
//                                    biased fixed-step baseline, at
//   "step": 0.5                      voxels per ray-march step
//
// Maths. sigma_t(x) = scale * d(x) * (sigma_a + sigma_s), d the density grid sampled
// trilinearly in index space (OpenVDB's BoxSampler), clamped at 0. The medium is empty
// outside the box of the density's positive values (active or not: samplers read both),
// dilated by one voxel (the trilinear interpolant's reach).
// Le(x) = emission * e(x) + blackbody_scale * B(T(x)), the emission grid e and temperature
// grid T sampled in their own index spaces; emitted per unit length as sigma_a Le.
//
// Majorants: that box is cut into cells of majorant_cell^3 voxels. A cell holds the
// largest density over its voxels dilated by one voxel on every side, so the trilinear
// interpolant anywhere in the cell (a convex combination of those voxels) never exceeds
// it; and the smallest, as the control of residual ratio tracking. A ray is clipped to
// the box first (an empty or missed grid costs no lookup), then walked cell by
// cell (Amanatides-Woo DDA in index space, where t is the same distance as in the world:
// the map is affine), one MajorantSegment per cell with a non-zero majorant.
//
// "auto": the cells pay for their walk where they save collisions. The mean of the cells'
// maxima over the box, against the largest, is the fraction of a global majorant's
// tentative collisions that the cells still make; above kAutoGlobalAbove (a dense grid,
// where one majorant is nearly tight) the walk costs more than it saves and the medium
// takes the global majorant. Measured (benchmarks/volumes, equal error against global):
// the grid gives 5.6x on the sparse smoke (fraction 0.05) and 0.72-0.95x on the dense
// 256^3 cloud (0.46); the threshold 0.4 lies between, nearer the dense side since the
// grid's loss there is small. The report's note gives the fraction and the choice.
//
// Ray marching hands back segments of `step` voxels, each uniform (MajorantSegment::uniform)
// with the coefficients at its midpoint: transmittance is exp(-sum sigma_t h), and free
// flights are exact within each step. Biased by the midpoint rule, at a fixed cost per unit
// length whatever the density.
#pragma once
#include <openvdb/openvdb.h>

#include <memory>
#include <string>

#include "core/math/transform.h"
#include "core/media/medium.h"

namespace lancer {

class Params;
class BuildContext;

constexpr float kAutoGlobalAbove = 0.4f;

struct VolumeGrids {
  openvdb::FloatGrid::ConstPtr density;      // required
  openvdb::FloatGrid::ConstPtr temperature;  // optional (null)
  openvdb::FloatGrid::ConstPtr emission;     // optional (null)
  std::string source;                        // for describe(): "smoke.vdb" or "particles (frame 12)"
};

struct GridMediumOptions {
  float scale = 1;
  Color sigmaA{0.f}, sigmaS{1.f};
  Color emission{1.f};
  float temperatureScale = 1, temperatureOffset = 0, blackbodyScale = 1;
  std::shared_ptr<PhaseFunction> phase;
  Transform toWorld;  // after each grid's own index-to-world map
  bool globalMajorant = false;
  bool autoMajorant = true;  // "majorant": "auto": grid or global by the grid's own majorants
  int majorantCell = 8;
  bool residualRatio = true;
  bool rayMarch = false;
  float stepVoxels = 0.5f;
};

// Reads the keys above (marking them read); errors name their JSON path.
GridMediumOptions readGridMediumOptions(const Params& params);

// Checks the grids' transforms (linear, cubic voxels) and the density's background (0),
// reserves the majorant grid's memory in the scene's budget, and builds the medium. The
// values must be finite: readVdbGrids checks a file's, the particle rasterizer makes them
// from finite particles. Errors go to params (the key "" or the grid's key).
std::unique_ptr<Medium> makeGridMedium(VolumeGrids grids, GridMediumOptions options, const Params& params,
                                       BuildContext& context);

// Density lookups made by this thread (trilinear samples of the density grid), for tests
// that count them: a ray that misses the grid must cost none.
uint64_t densityLookupsOnThisThread();

}  // namespace lancer
