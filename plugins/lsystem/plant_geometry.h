// What the turtle (turtle.h) and the fractal tree (fractal_tree.h) build, before it goes to
// Embree: pieces of geometry, each in a space of its own, and parts that place them.
//
// A piece holds branches and leaves: branches as cones (Embree's round linear curves: a
// radius at each end, linear between), leaves as triangles. Part 0 places the trunk's
// piece, piece 0, as it is; every other part places a repeated sub-tree (a piece built
// once) by a rigid motion, or a similarity for the fractal tree, with a colour offset, so
// a plant of many equal branches costs one copy of each (plant_shape.h traces it).
#pragma once
#include <cstdint>
#include <vector>

#include "core/geometry/embree_scene.h"
#include "core/math/transform.h"
#include "core/math/vec.h"

namespace lancer::lsystem {

struct PlantPiece {
  std::vector<CurveVertex> branchPoints;  // two a branch: its start and its end
  std::vector<uint32_t> branchColor;      // the colour index of each branch
  std::vector<Vec3f> leafPositions;
  std::vector<uint32_t> leafIndices;  // three a triangle
  std::vector<uint32_t> leafColor;    // the colour index of each triangle

  size_t branchCount() const { return branchColor.size(); }
  size_t leafCount() const { return leafColor.size(); }
  void addBranch(const Vec3f& a, float ra, const Vec3f& b, float rb, uint32_t color) {
    branchPoints.push_back({a, ra});
    branchPoints.push_back({b, rb});
    branchColor.push_back(color);
  }
};

struct PlantPart {
  uint32_t piece = 0;
  Transform toPlant;         // the piece's space to the plant's
  uint32_t colorOffset = 0;  // added to the piece's colour indices
};

struct PlantGeometry {
  std::vector<PlantPiece> pieces{1};
  std::vector<PlantPart> parts{1};

  // What it would be if every part were a copy (the report's "flattened" counts), and
  // what is stored.
  uint64_t flattenedBranches() const { return flattened(&PlantPiece::branchCount); }
  uint64_t flattenedLeaves() const { return flattened(&PlantPiece::leafCount); }
  uint64_t storedBranches() const { return stored(&PlantPiece::branchCount); }
  uint64_t storedLeaves() const { return stored(&PlantPiece::leafCount); }

 private:
  using Count = size_t (PlantPiece::*)() const;
  uint64_t flattened(Count count) const {
    uint64_t n = 0;
    for (const PlantPart& p : parts) n += (pieces[p.piece].*count)();
    return n;
  }
  uint64_t stored(Count count) const {
    uint64_t n = 0;
    for (const PlantPiece& p : pieces) n += (p.*count)();
    return n;
  }
};

}  // namespace lancer::lsystem
