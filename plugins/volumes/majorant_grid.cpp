#include "plugins/volumes/majorant_grid.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace lancer {

namespace {

openvdb::Coord cellCounts(const openvdb::CoordBBox& box, int cell) {
  // Continuous extent [lo - 1, hi + 1]: hi - lo + 2 voxels per axis.
  openvdb::Coord extent = box.max() - box.min() + openvdb::Coord(2);
  return openvdb::Coord((extent.x() + cell - 1) / cell, (extent.y() + cell - 1) / cell,
                        (extent.z() + cell - 1) / cell);
}

}  // namespace

// Outside the box, dilated by one voxel, the density is 0: the trilinear interpolant at a
// continuous index x reads voxels floor(x) and floor(x) + 1 only. (The medium checks that
// the background is 0.)
openvdb::CoordBBox MajorantGrid::positiveBox(const openvdb::FloatGrid& grid) {
  openvdb::CoordBBox box;  // empty
  for (auto it = grid.cbeginValueAll(); it; ++it)
    if (*it > 0) box.expand(it.getBoundingBox());
  return box;
}

uint64_t MajorantGrid::bytesFor(const openvdb::CoordBBox& box, int cellVoxels) {
  if (box.empty()) return 0;
  openvdb::Coord n = cellCounts(box, cellVoxels);
  return uint64_t(n.x()) * n.y() * n.z() * sizeof(Cell);
}

MajorantGrid::MajorantGrid(const openvdb::FloatGrid& grid, const openvdb::CoordBBox& box, int cellVoxels,
                           bool withMinimum)
    : cell_(cellVoxels) {
  if (box.empty()) return;
  dims_ = cellCounts(box, cell_);
  const openvdb::Coord lo = box.min() - openvdb::Coord(1);
  const openvdb::Coord hi = box.max() + openvdb::Coord(1);
  origin_ = openvdb::Vec3d(lo.x(), lo.y(), lo.z());
  end_ = openvdb::Vec3d(hi.x(), hi.y(), hi.z());
  cells_.assign(size_t(dims_.x()) * dims_.y() * dims_.z(), Cell{});

  // Cell c spans [lo + c C, lo + (c + 1) C] and reads voxels lo + c C - 1 ... lo + (c + 1) C + 1
  // (its dilation). So a voxel x bounds the cells ceil((x - lo - 1) / C) - 1 ... floor((x - lo + 1) / C).
  auto firstCell = [&](int x, int a) {
    int v = x - lo[a] - 1;
    int c = (v >= 0 ? (v + cell_ - 1) / cell_ : -((-v) / cell_)) - 1;
    return std::max(c, 0);
  };
  auto lastCell = [&](int x, int a) {
    int v = x - lo[a] + 1;
    int c = v >= 0 ? v / cell_ : -((-v + cell_ - 1) / cell_);
    return std::min(c, dims_[a] - 1);
  };
  // Every value (voxels and tiles, active or not), clamped at 0: densities are never negative.
  for (auto it = grid.cbeginValueAll(); it; ++it) {
    float value = std::max(*it, 0.f);
    if (!(value > 0)) continue;
    openvdb::CoordBBox b = it.getBoundingBox();
    int c0[3], c1[3];
    for (int a = 0; a < 3; ++a) c0[a] = firstCell(b.min()[a], a), c1[a] = lastCell(b.max()[a], a);
    for (int k = c0[2]; k <= c1[2]; ++k)
      for (int j = c0[1]; j <= c1[1]; ++j)
        for (int i = c0[0]; i <= c1[0]; ++i) {
          Cell& c = cells_[index(i, j, k)];
          c.max = std::max(c.max, value);
        }
  }
  double sum = 0;
  for (const Cell& c : cells_) {
    globalMax_ = std::max(globalMax_, c.max);
    sum += c.max;
  }
  meanMax_ = float(sum / double(cells_.size()));
  if (!withMinimum) return;

  // Minima: every voxel of each non-empty cell's dilation, through an accessor per task.
  tbb::parallel_for(tbb::blocked_range<int>(0, dims_.z()), [&](const tbb::blocked_range<int>& range) {
    auto accessor = grid.getConstUnsafeAccessor();
    for (int k = range.begin(); k != range.end(); ++k)
      for (int j = 0; j < dims_.y(); ++j)
        for (int i = 0; i < dims_.x(); ++i) {
          Cell& c = cells_[index(i, j, k)];
          if (!(c.max > 0)) continue;
          openvdb::Coord from = lo + openvdb::Coord(i * cell_ - 1, j * cell_ - 1, k * cell_ - 1);
          openvdb::Coord to = from + openvdb::Coord(cell_ + 2);
          float lowest = c.max;
          openvdb::Coord x;
          for (x[2] = from[2]; x[2] <= to[2] && lowest > 0; ++x[2])
            for (x[1] = from[1]; x[1] <= to[1] && lowest > 0; ++x[1])
              for (x[0] = from[0]; x[0] <= to[0] && lowest > 0; ++x[0])
                lowest = std::min(lowest, std::max(accessor.getValue(x), 0.f));
          c.min = lowest;
        }
  });
}

bool MajorantGrid::clip(const openvdb::Vec3d& o, const openvdb::Vec3d& d, double tMax, double& t0,
                        double& t1) const {
  if (cells_.empty()) return false;
  openvdb::Vec3d hi = boxMax();
  t0 = 0;
  t1 = tMax;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < origin_[a] || o[a] > hi[a]) return false;
      continue;
    }
    double inv = 1.0 / d[a];
    double ta = (origin_[a] - o[a]) * inv, tb = (hi[a] - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 < t1;
}

}  // namespace lancer
