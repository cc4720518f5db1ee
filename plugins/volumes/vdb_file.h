// Reading float grids from a .vdb file through OpenVDB, with the checks that keep a bad
// file to one clear line: the file's magic number, a grid name that is missing (the
// message lists the file's grids), a grid that is not a float grid, a non-linear or
// non-uniform voxel transform, non-finite voxel values, and OpenVDB's own exceptions
// (a truncated or corrupt file) turned into lancer::Error.
#pragma once
#include <openvdb/openvdb.h>

#include <string>
#include <vector>

#include "core/error.h"

namespace lancer {

// Calls openvdb::initialize() once per process (registers the grid types; thread-safe).
void initializeOpenVdb();

struct VdbGridRequest {
  std::string name;  // the grid's name in the file
  std::string key;   // the scene key that named it ("density_grid"), for messages
};

// A problem with one requested grid: `key` is the scene key that named it, and the
// message "DISPLAYNAME: no grid 'dens' (the file has: density, temperature)".
struct VdbGridError : KeyedError {
  using KeyedError::KeyedError;
};

// The grids of `bytes` (a whole .vdb file) named by `requests`, in that order. Errors:
// lancer::Error("DISPLAYNAME: message") for the file, VdbGridError for a grid.
std::vector<openvdb::FloatGrid::Ptr> readVdbGrids(const std::string& bytes, const std::string& displayName,
                                                  const std::vector<VdbGridRequest>& requests);

// Checks that a grid can be rendered: a linear transform with cubic voxels, finite values.
// Returns "" or the problem ("voxels are not cubic (0.1 x 0.1 x 0.2)").
// checkGridTransform is its first half (the transform only), without the pass over the values.
std::string checkGridTransform(const openvdb::FloatGrid& grid);
std::string checkRenderableGrid(const openvdb::FloatGrid& grid);

}  // namespace lancer
