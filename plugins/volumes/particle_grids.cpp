#include "plugins/volumes/particle_grids.h"

#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointDataGrid.h>
#include <openvdb/points/PointRasterizeTrilinear.h>
#include <openvdb/points/PointTransfer.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tools/PointIndexGrid.h>

#include "core/sampling/warps.h"       // luminance
#include "plugins/volumes/vdb_file.h"  // initializeOpenVdb

namespace lancer::particles {

namespace {

using openvdb::Coord;
using openvdb::CoordBBox;
using openvdb::FloatTree;
using openvdb::Index;
using openvdb::points::PointDataTree;

// Mass and mass x luminance, spread by the hat weights around each point, not normalised
// (the sums are the point of it); finalize() turns them into density and emission.
struct MassTransfer : public openvdb::points::VolumeTransfer<FloatTree, FloatTree> {
  using BaseT = openvdb::points::VolumeTransfer<FloatTree, FloatTree>;
  using PositionHandle = openvdb::points::AttributeHandle<openvdb::Vec3f>;
  using FloatHandle = openvdb::points::AttributeHandle<float>;
  static constexpr Index DIM = FloatTree::LeafNodeType::DIM;
  static constexpr Index LOG2DIM = FloatTree::LeafNodeType::LOG2DIM;

  MassTransfer(FloatTree& mass, FloatTree& emission, size_t p, size_t m, size_t y, float inverseVolume)
      : BaseT(mass, emission), pIndex(p), mIndex(m), yIndex(y), inverseVolume(inverseVolume) {}
  MassTransfer(const MassTransfer& o)
      : BaseT(o), pIndex(o.pIndex), mIndex(o.mIndex), yIndex(o.yIndex), inverseVolume(o.inverseVolume) {}

  static openvdb::Int32 range() { return 1; }
  openvdb::Int32 range(const Coord&, size_t) const { return 1; }

  bool startPointLeaf(const PointDataTree::LeafNodeType& leaf) {
    position = std::make_unique<PositionHandle>(leaf.constAttributeArray(pIndex));
    mass = std::make_unique<FloatHandle>(leaf.constAttributeArray(mIndex));
    lum = std::make_unique<FloatHandle>(leaf.constAttributeArray(yIndex));
    return true;
  }
  bool endPointLeaf(const PointDataTree::LeafNodeType&) { return true; }

  static float hat(float x) { return std::max(0.0f, 1.0f - std::abs(x)); }

  // As OpenVDB's CellCenteredTransfer, without the division by the weights.
  void rasterizePoint(const Coord& ijk, const Index id, const CoordBBox& bounds) {
    const openvdb::Vec3f P = position->get(id);  // in [-0.5, 0.5] about the voxel ijk
    CoordBBox box(ijk, ijk);
    for (int a = 0; a < 3; ++a) (P[a] < 0 ? box.min()[a] -= 1 : box.max()[a] += 1);
    box.intersect(bounds);
    if (box.empty()) return;
    float* m = buffer<0>();
    float* e = buffer<1>();
    const auto& active = *this->mask<0>();
    const float pm = mass->get(id), py = lum->get(id);
    for (Coord c = box.min(); c.x() <= box.max().x(); ++c.x()) {
      const float wx = hat(P.x() - float(c.x() - ijk.x()));
      for (c.y() = box.min().y(); c.y() <= box.max().y(); ++c.y()) {
        const float wy = hat(P.y() - float(c.y() - ijk.y()));
        for (c.z() = box.min().z(); c.z() <= box.max().z(); ++c.z()) {
          const Index offset = FloatTree::LeafNodeType::coordToOffset(c);
          if (!active.isOn(offset)) continue;
          const float w = wx * wy * hat(P.z() - float(c.z() - ijk.z())) * pm;
          m[offset] += w;
          e[offset] += w * py;
        }
      }
    }
  }

  bool finalize(const Coord&, size_t) {
    float* m = buffer<0>();
    float* e = buffer<1>();
    for (auto it = this->mask<0>()->beginOn(); it; ++it) {
      const Index o = it.pos();
      e[o] = m[o] > 0 ? e[o] / m[o] : 0.0f;
      m[o] *= inverseVolume;
    }
    return true;
  }

  size_t pIndex, mIndex, yIndex;
  float inverseVolume;
  std::unique_ptr<PositionHandle> position;
  std::unique_ptr<FloatHandle> mass, lum;
};

struct PointSet {
  openvdb::math::Transform::Ptr transform;
  openvdb::points::PointDataGrid::Ptr points;
};

// The particles with mass as a PointDataGrid with float attributes "mass" and "Y".
PointSet makePoints(const Frame& frame, float voxelSize) {
  initializeOpenVdb();
  std::vector<openvdb::Vec3f> positions;
  std::vector<float> masses, lums;
  for (const Particle& p : frame.particles) {
    double m = particleMass(p);
    if (!(m > 0)) continue;
    positions.emplace_back(p.position.x, p.position.y, p.position.z);
    masses.push_back(float(m));
    lums.push_back(luminance(p.color));
  }
  PointSet set;
  set.transform = openvdb::math::Transform::createLinearTransform(voxelSize);
  openvdb::points::PointAttributeVector<openvdb::Vec3f> positionArray(positions);
  auto index =
      openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(positionArray, *set.transform);
  set.points =
      openvdb::points::createPointDataGrid<openvdb::points::NullCodec, openvdb::points::PointDataGrid>(
          *index, positionArray, *set.transform);
  auto& tree = set.points->tree();
  auto addFloat = [&](const char* name, const std::vector<float>& values) {
    openvdb::points::appendAttribute<float>(tree, name);
    openvdb::points::PointAttributeVector<float> array(values);
    openvdb::points::populateAttribute<PointDataTree, openvdb::tools::PointIndexTree,
                                       openvdb::points::PointAttributeVector<float>>(tree, index->tree(),
                                                                                     name, array);
  };
  addFloat("mass", masses);
  addFloat("Y", lums);
  return set;
}

}  // namespace

double particleMass(const Particle& p) {
  double r = p.size;
  return double(p.opacity()) * (4.0 / 3.0) * kPi * r * r * r;
}

VolumeGrids rasterize(const Frame& frame, float voxelSize, const std::string& source) {
  PointSet set = makePoints(frame, voxelSize);
  auto density = openvdb::FloatGrid::create(0.0f);
  auto emission = openvdb::FloatGrid::create(0.0f);
  density->setTransform(set.transform);
  emission->setTransform(set.transform->copy());
  density->setName("density");
  emission->setName("emission");
  density->setGridClass(openvdb::GRID_FOG_VOLUME);
  FloatTree& m = density->tree();
  FloatTree& e = emission->tree();
  m.topologyUnion(set.points->tree());
  openvdb::tools::dilateActiveValues(m, 1, openvdb::tools::NN_FACE_EDGE_VERTEX, openvdb::tools::EXPAND_TILES);
  m.voxelizeActiveTiles();
  e.topologyUnion(m);
  auto leafCount = set.points->tree().leafCount();
  if (leafCount > 0) {
    const auto& descriptor = set.points->tree().cbeginLeaf()->attributeSet().descriptor();
    MassTransfer transfer(m, e, descriptor.find("P"), descriptor.find("mass"), descriptor.find("Y"),
                          float(1.0 / (double(voxelSize) * voxelSize * voxelSize)));
    openvdb::points::rasterize(*set.points, transfer);
  }
  m.prune();
  e.prune();
  VolumeGrids grids;
  grids.density = density;
  grids.emission = emission;
  grids.source = source;
  return grids;
}

openvdb::FloatGrid::Ptr rasterizeTrilinearAverage(const Frame& frame, float voxelSize) {
  PointSet set = makePoints(frame, voxelSize);
  auto tree = openvdb::points::rasterizeTrilinear</*staggered=*/false, float>(set.points->tree(), "mass");
  auto grid = openvdb::FloatGrid::create(tree);
  grid->setTransform(set.transform);
  return grid;
}

double gridMass(const openvdb::FloatGrid& density) {
  double sum = 0;
  for (auto it = density.cbeginValueOn(); it; ++it) sum += double(*it) * double(it.getVoxelCount());
  openvdb::Vec3d v = density.voxelSize();
  return sum * v.x() * v.y() * v.z();
}

uint64_t rasterBytes(int64_t particles) {
  // Points: position, two floats, the index grid; trees: 8 voxels a particle, 4 bytes each,
  // leaves taken as half full.
  return uint64_t(std::max<int64_t>(particles, 0)) * (40 + 2 * 8 * 4 * 2);
}

}  // namespace lancer::particles
