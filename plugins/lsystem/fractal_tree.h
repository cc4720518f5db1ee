// Fractal trees from an initiator and a generator (seed 3.7.3.1, Figure 3.7-3): a tree is
// branches, and each branch is a smaller copy of the tree.
//
// The initiator is one branch, from (0,0,0) to (0,1,0) in its own unit frame, placed as a
// trunk of `length` and base `radius`. The generator is a list of branches in that same
// unit frame, each from `start` to `end` with a `roll` (degrees about its own axis). One
// level of the construction replaces every branch by the generator mapped onto it: the
// similarity that takes the unit frame's (0,0,0)-(0,1,0) to the branch, its x axis turned
// from the parent's by the least rotation, then rolled. Generator branches with
// "replace": false stay as they are (a trunk between forks, say). After `depth` levels
// the remaining branches are drawn as cones; their radii scale with their lengths (the
// copies are exact similarities), the top radius of each being `taper` times its base.
// `leaf_size` > 0 puts a leaf at the end of every last-level branch: a rhombus that many
// times the branch's length, half as wide (colour index 1; branches have 0).
//
// Every sub-tree of a level is a similar copy of every other: with instancing, the sub-tree
// of k = depth/2 levels is one piece, placed once per branch of level depth - k, so a tree
// of g^n branches stores about 2 g^(n/2). k grows while that piece would hold fewer than
// minPrimitives branches and leaves; a tree too small for any k is drawn flat.
#pragma once
#include <vector>

#include "plugins/lsystem/plant_geometry.h"

namespace lancer::lsystem {

struct GeneratorBranch {
  Vec3d start{0, 0, 0}, end{0, 1, 0};
  double roll = 0;
  bool replace = true;
};

struct FractalTreeSettings {
  std::vector<GeneratorBranch> generator;
  int depth = 5;
  double length = 1, radius = 0.05, taper = 1;
  double leafSize = 0;
  bool instancing = true;
  uint64_t minPrimitives = 1024;  // the smallest piece worth placing (as for the turtle)
  uint64_t maxBranches = 20'000'000;
};

// Throws lancer::Error when the tree would have more than maxBranches branches.
PlantGeometry buildFractalTree(const FractalTreeSettings& settings);

// The similarity of one generator branch in the unit frame (for tests).
Transform generatorFrame(const GeneratorBranch& g);

}  // namespace lancer::lsystem
