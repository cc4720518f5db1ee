#include "plugins/lsystem/fractal_tree.h"

#include <cmath>

#include "core/error.h"

namespace lancer::lsystem {
namespace {

// The least rotation taking unit a to unit b (Rodrigues), as a row-major 3x3.
void leastRotation(const Vec3d& a, const Vec3d& b, double m[9]) {
  Vec3d v = cross(a, b);
  double c = dot(a, b);
  if (c < -1 + 1e-12) {  // opposite: half a turn about any axis orthogonal to a
    Vec3d axis =
        std::abs(a.x) < 0.9 ? normalize(cross(a, Vec3d(1, 0, 0))) : normalize(cross(a, Vec3d(0, 0, 1)));
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) m[3 * r + k] = 2 * axis[r] * axis[k] - (r == k ? 1 : 0);
    return;
  }
  double f = 1 / (1 + c);
  double vx[9] = {0, -v.z, v.y, v.z, 0, -v.x, -v.y, v.x, 0};
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) {
      double vx2 = 0;
      for (int j = 0; j < 3; ++j) vx2 += vx[3 * r + j] * vx[3 * j + k];
      m[3 * r + k] = (r == k ? 1 : 0) + vx[3 * r + k] + f * vx2;
    }
}

struct Builder {
  const FractalTreeSettings& s;
  std::vector<Transform> frames;  // of the generator's branches
  PlantGeometry out;
  uint64_t drawn = 0;             // branches of the flattened tree so far
  uint64_t instanceBranches = 0;  // those a part of the instanced piece stands for

  // Draws the tree of `levels` levels whose initiator is placed by `frame` into piece;
  // at level `instanceAt` levels from the bottom, the branches become parts of `instance`
  // (when it is given).
  void grow(const Transform& frame, int levels, PlantPiece& piece, int instanceAt, uint32_t instance) {
    if (instance && levels == instanceAt) {
      count(instanceBranches);
      out.parts.push_back({instance, frame, 0});
      return;
    }
    if (levels == 0) {
      drawBranch(frame, piece);
      if (s.leafSize > 0) addLeaf(frame, piece);
      return;
    }
    for (size_t k = 0; k < s.generator.size(); ++k) {
      Transform child = frame * frames[k];
      if (s.generator[k].replace)
        grow(child, levels - 1, piece, instanceAt, instance);
      else
        drawBranch(child, piece);
    }
  }

  void count(uint64_t branches) {
    drawn += branches;
    if (drawn > s.maxBranches)
      throw Error("the fractal tree has more than " + std::to_string(s.maxBranches) +
                  " branches (lower 'depth', or raise 'max_branches')");
  }

  // The unit branch placed by `frame`, as a cone whose radii scale with its length.
  void drawBranch(const Transform& frame, PlantPiece& piece) {
    count(1);
    Vec3d a = frame.point(Vec3d(0, 0, 0)), b = frame.point(Vec3d(0, 1, 0));
    float r = float(s.radius / s.length * length(b - a));
    piece.addBranch(Vec3f(a), r, Vec3f(b), float(r * s.taper), 0);
  }

  // A rhombus beyond the branch's end, leafSize times the branch's length and half as
  // wide, tilted out of the branch's axis (in the branch's unit frame).
  void addLeaf(const Transform& frame, PlantPiece& piece) {
    double l = s.leafSize;
    Vec3d corners[4] = {
        {0, 1, 0}, {0.25 * l, 1 + 0.5 * l, 0.2 * l}, {0, 1 + l, 0.3 * l}, {-0.25 * l, 1 + 0.5 * l, 0.2 * l}};
    uint32_t base = uint32_t(piece.leafPositions.size());
    for (const Vec3d& c : corners) piece.leafPositions.push_back(Vec3f(frame.point(c)));
    piece.leafIndices.insert(piece.leafIndices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    piece.leafColor.insert(piece.leafColor.end(), {1, 1});
  }
};

// The branches of a sub-tree of `levels` levels, B(0) = 1, B(k) = kept + replaced B(k - 1),
// and its last-level branches, replaced^levels (saturating: only compared with limits).
void subtreeCounts(const FractalTreeSettings& s, int levels, uint64_t& branches, uint64_t& last) {
  uint64_t replaced = 0, kept = 0;
  for (const GeneratorBranch& g : s.generator) (g.replace ? replaced : kept) += 1;
  branches = 1, last = 1;
  for (int k = 0; k < levels && branches < (uint64_t(1) << 40); ++k) {
    branches = kept + replaced * branches;
    last *= replaced;
  }
}

// Its branches and leaf triangles (two a last-level branch with leaves).
uint64_t subtreePrimitives(const FractalTreeSettings& s, int levels) {
  uint64_t branches, last;
  subtreeCounts(s, levels, branches, last);
  return branches + (s.leafSize > 0 ? 2 * last : 0);
}

}  // namespace

Transform generatorFrame(const GeneratorBranch& g) {
  Vec3d axis = g.end - g.start;
  double len = length(axis);
  double r[9];
  leastRotation(Vec3d(0, 1, 0), axis / len, r);
  Transform rotation({r[0], r[1], r[2], 0, r[3], r[4], r[5], 0, r[6], r[7], r[8], 0, 0, 0, 0, 1});
  return Transform::translate(g.start) * rotation * Transform::rotate(Vec3d(0, 1, 0), g.roll) *
         Transform::scale(Vec3d(len, len, len));
}

PlantGeometry buildFractalTree(const FractalTreeSettings& s) {
  Builder b{s, {}, {}, 0};
  for (const GeneratorBranch& g : s.generator) b.frames.push_back(generatorFrame(g));
  Transform trunk = Transform::scale(Vec3d(s.length, s.length, s.length));
  // The sub-tree of depth/2 levels, in the unit frame, as one piece placed once per branch
  // of the level above it.
  int instanceLevels = s.instancing && s.depth >= 2 ? s.depth / 2 : 0;
  while (instanceLevels > 0 && instanceLevels < s.depth &&
         subtreePrimitives(s, instanceLevels) < s.minPrimitives)
    ++instanceLevels;
  if (instanceLevels >= s.depth) instanceLevels = 0;
  uint32_t instance = 0;
  if (instanceLevels > 0) {
    b.out.pieces.emplace_back();
    instance = 1;
    b.grow(Transform(), instanceLevels, b.out.pieces[1], -1, 0);
    b.instanceBranches = b.drawn;  // the piece counts once a part, not on its own
    b.drawn = 0;
  }
  b.grow(trunk, s.depth, b.out.pieces[0], instanceLevels, instance);
  // The piece was drawn in the unit frame with radii relative to the trunk's length; its
  // parts carry the trunk's scale already (they are placed from `trunk`).
  return std::move(b.out);
}

}  // namespace lancer::lsystem
