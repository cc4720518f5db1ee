// Particles rasterized into VDB grids (density and emission) with OpenVDB's point tools,
// for the `particles` medium's grid rendering: the grids go to makeGridMedium
// (grid_medium.h) and are rendered as a medium among surfaces.
//
// Each particle carries the mass m = (1 - transparency) (4/3) pi size^3: its opacity times
// the volume of its sphere, so that a region packed with opaque particles has density
// near 1 (the medium's `scale` and sigma_a/sigma_s then give it its coefficients). The
// particles go into an OpenVDB PointDataGrid (points::createPointDataGrid) of the grid's
// transform (voxels of `voxel_size`, voxel centres at integer index coordinates), and a
// transfer scheme of points::rasterize (PointTransfer.h) spreads each particle's mass over
// the 8 voxels around it with trilinear (hat) weights, which sum to 1:
//
//   density(v)  = sum_i m_i w_i(v) / voxel_size^3           (mass per unit volume)
//   emission(v) = sum_i m_i w_i(v) Y_i / sum_i m_i w_i(v)   (the mass-weighted luminance of
//                 the particles' colours, Y = 0.2126 R + 0.7152 G + 0.0722 B)
//
// so the grid's mass, sum_v density(v) voxel_size^3, is the particles' total mass (up to
// float rounding), and the power emitted, sigma_a density Le with Le = emission(v) times
// the medium's `emission` colour, follows the particles' mass and brightness. OpenVDB's own
// points::rasterizeTrilinear divides each voxel by its weights (the PIC/FLIP average of an
// attribute), which does not conserve mass; that is why this is a transfer of its own
// (tests/cpp/test_particles.cpp compares the two). The grids keep one emission value per
// voxel: the particles' hues are not kept (the medium's `emission` colour tints them).
#pragma once
#include <openvdb/openvdb.h>

#include <string>

#include "plugins/volumes/grid_medium.h"
#include "plugins/volumes/particle_system.h"

namespace lancer::particles {

double particleMass(const Particle& p);

// The grids of `frame` with voxels of edge `voxelSize`; `source` names them ("particles
// 'fire' (frame 12)"). Particles without mass are left out; an empty frame gives grids with
// no active voxel. Uses the calling thread's TBB arena.
VolumeGrids rasterize(const Frame& frame, float voxelSize, const std::string& source);

// The same attribute rasterized by OpenVDB's points::rasterizeTrilinear (normalised by the
// weights), for the test that shows why it is not used.
openvdb::FloatGrid::Ptr rasterizeTrilinearAverage(const Frame& frame, float voxelSize);

// sum over active voxels of value * voxelSize^3.
double gridMass(const openvdb::FloatGrid& density);

// An upper estimate of the memory rasterize() takes for `particles` particles (the point
// grid, and two float trees with up to 8 voxels a particle in 512-voxel leaves).
uint64_t rasterBytes(int64_t particles);

}  // namespace lancer::particles
