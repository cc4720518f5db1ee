// The majorant grid of a density grid: a coarse dense grid over the box of its positive
// values in index space, each cell of C^3 voxels holding the largest and the
// smallest density over the cell's voxels dilated by one on every side (the voxels the
// trilinear interpolant reads anywhere in the cell), and its walk along a ray.
//
// Why not OpenVDB's VolumeHDDA: it visits the tree's nodes, whose values are not bounds
// of the trilinear interpolant (a voxel just outside a leaf raises the density inside
// it); on an empty grid with a semi-infinite ray it loops in proportion to the ray's end;
// and its intersector copies are shallow (one per thread). The walk here is the
// Amanatides-Woo DDA over a dense array of cells, after clipping the ray to the box.
#pragma once
#include <openvdb/openvdb.h>

#include <cstdint>
#include <vector>

namespace lancer {

class MajorantGrid {
 public:
  // The box of every voxel and tile of `grid` holding a positive value, active or not
  // (OpenVDB's samplers read inactive values too); one pass over the grid's values.
  static openvdb::CoordBBox positiveBox(const openvdb::FloatGrid& grid);
  // Bytes the grid of a box and cell size takes, for the memory budget before building.
  static uint64_t bytesFor(const openvdb::CoordBBox& box, int cellVoxels);

  // The majorants of `grid` (values clamped at 0) over `box` (its positiveBox) with cells
  // of `cellVoxels` voxels; withMinimum: also the cells' minima (residual ratio tracking's
  // controls; 0 otherwise).
  MajorantGrid(const openvdb::FloatGrid& grid, const openvdb::CoordBBox& box, int cellVoxels,
               bool withMinimum);
  MajorantGrid(const openvdb::FloatGrid& grid, int cellVoxels, bool withMinimum)
      : MajorantGrid(grid, positiveBox(grid), cellVoxels, withMinimum) {}

  bool empty() const { return cells_.empty(); }
  // The box (index space, continuous coordinates) outside which the density is 0: the
  // positive values' voxels dilated by one. The cells cover it, rounded up to whole cells.
  openvdb::Vec3d boxMin() const { return origin_; }
  openvdb::Vec3d boxMax() const { return end_; }
  float globalMaximum() const { return globalMax_; }
  // The mean of the cells' maxima over the whole grid of cells, empty ones included: the
  // fraction meanMaximum() / globalMaximum() of the tentative collisions one global
  // majorant would make that the cells still make.
  float meanMaximum() const { return meanMax_; }
  int cellVoxels() const { return cell_; }
  openvdb::Coord dims() const { return dims_; }
  float maximum(int i, int j, int k) const { return cells_[index(i, j, k)].max; }
  float minimum(int i, int j, int k) const { return cells_[index(i, j, k)].min; }

  // Clips origin + t dir (index space) to the box and [0, tMax]; false when it misses.
  bool clip(const openvdb::Vec3d& origin, const openvdb::Vec3d& dir, double tMax, double& t0,
            double& t1) const;

  // Walks the cells that origin + t dir crosses for t in [t0, t1] (a clipped range), in
  // order: f(double ta, double tb, float maxDensity, float minDensity) -> bool (false stops).
  template <typename F>
  void walk(const openvdb::Vec3d& origin, const openvdb::Vec3d& dir, double t0, double t1, F&& f) const;

 private:
  struct Cell {
    float max = 0, min = 0;
  };
  size_t index(int i, int j, int k) const { return (size_t(k) * dims_.y() + j) * dims_.x() + i; }
  openvdb::Vec3d origin_;  // index-space corner of cell (0, 0, 0)
  openvdb::Vec3d end_;     // the far corner of the box (not of the last cells)
  openvdb::Coord dims_{0, 0, 0};
  int cell_ = 8;
  float globalMax_ = 0, meanMax_ = 0;
  std::vector<Cell> cells_;
};

template <typename F>
void MajorantGrid::walk(const openvdb::Vec3d& o, const openvdb::Vec3d& d, double t0, double t1, F&& f) const {
  // The cell of the entry point, then per axis the t of the next cell boundary and the t
  // between boundaries (Amanatides and Woo 1987). The entry point is nudged to the middle
  // of [t0, t1] in its cell choice only, never in the t handed back.
  int cell[3], step[3], last[3] = {dims_.x() - 1, dims_.y() - 1, dims_.z() - 1};
  double next[3], delta[3];
  const double tEntry = t0 + 1e-9 * (t1 - t0);
  for (int a = 0; a < 3; ++a) {
    double p = (o[a] + d[a] * tEntry - origin_[a]) / cell_;
    cell[a] = std::min(std::max(int(std::floor(p)), 0), last[a]);
    if (d[a] > 0) {
      step[a] = 1;
      next[a] = (origin_[a] + (cell[a] + 1) * double(cell_) - o[a]) / d[a];
      delta[a] = cell_ / d[a];
    } else if (d[a] < 0) {
      step[a] = -1;
      next[a] = (origin_[a] + cell[a] * double(cell_) - o[a]) / d[a];
      delta[a] = -cell_ / d[a];
    } else {
      step[a] = 0;
      next[a] = delta[a] = std::numeric_limits<double>::infinity();
    }
  }
  for (double t = t0; t < t1;) {
    int a = next[0] < next[1] ? (next[0] < next[2] ? 0 : 2) : (next[1] < next[2] ? 1 : 2);
    double end = std::min(next[a], t1);
    const Cell& c = cells_[index(cell[0], cell[1], cell[2])];
    if (end > t && c.max > 0 && !f(t, end, c.max, c.min)) return;
    t = end;
    cell[a] += step[a];
    if (cell[a] < 0 || cell[a] > last[a]) return;
    next[a] += delta[a];
  }
}

}  // namespace lancer
