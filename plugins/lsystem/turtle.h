// The turtle of ABOP (sections 1.5, 1.10), in 3D, that turns a word (grammar.h) into a
// plant (plant_geometry.h).
//
// The state: a position P and an orientation, three unit vectors H (heading), L (left) and
// U (up) with H x L = U; a width, a step length, a colour index. It starts at the origin
// with H = +y, L = -x, U = +z (lancer is y-up: plants grow up). The rotations are right-
// handed by the angle delta (or the module's parameter, in degrees) about one vector:
//   +  -   about U, by +delta and -delta (turn left, right: H towards L, away from it)
//   &  ^   about L, by +delta and -delta (pitch down: H towards -U; up)
//   \  /   about H, by +delta and -delta (roll left: L towards U; right)
//   |      about U by 180 degrees (turn around)
//   $      roll about H until L is horizontal (L = (y x H)/|y x H|, ABOP 1.10.3)
// The moves (the module's parameter, or the step):
//   F      move by step along H, drawing a branch: a cone of the current width
//   f      move without drawing
// and the rest:
//   [  ]   push and pop the whole state (a branch)
//   {  }   start a leaf; close it: the positions the turtle took inside (the one at '{',
//          then one after each move, F or f, or at '.') make a polygon, triangulated as a
//          fan from the first (leaves are convex in ABOP's examples)
//   .      record the position in the current leaf
//   !      width *= width_decay, or !(w): width = w
//   "      step *= step_decay, or "(s): step = s
//   '      the next colour: index + 1 (the shape's "colors" list gives the colours)
// Any other symbol (A, L, S, ...) draws nothing.
//
// Branches taper: when F continues an axis (its start is the end of the branch drawn last
// on the same axis, nothing between them but turns), that branch's end takes the radius of
// the new one, so a trunk narrows continuously from one '!' to the next. '[' starts an axis
// of its own: a lateral branch leaves its parent's end alone. F(0) draws nothing.
//
// Instancing: a branch [...] that occurs at least twice with the same modules, width and
// step and draws at least minPrimitives branches and leaf triangles becomes a piece built
// once (smaller pieces cost more render time, one traversal of their own for each ray that
// reaches them, than they save memory: benchmarks/lsystem); every
// occurrence is a part placed by the turtle's frame at its '[' with its colour offset.
// Brackets restore the state, so what follows an instanced branch is drawn as without
// instancing. A branch is not instanced when it holds '$' (it depends on the absolute
// orientation), when it is inside a leaf, or when its leaves are not closed inside it.
#pragma once
#include <string>

#include "plugins/lsystem/grammar.h"
#include "plugins/lsystem/plant_geometry.h"

namespace lancer::lsystem {

struct TurtleSettings {
  double angle = 22.5;  // delta, degrees
  double step = 1;
  double width = 0.1;  // the diameter of a branch
  double widthDecay = 0.7;
  double stepDecay = 0.9;
  bool instancing = true;
  size_t minModules = 8;        // a shorter branch is not looked for
  size_t minPrimitives = 1024;  // a smaller piece is drawn in place
};

struct TurtleStats {
  size_t instancedBranches = 0;  // occurrences placed as parts
};

// Throws lancer::Error for a ']' without '[', a '}' without '{', a '[' or '{' left open.
PlantGeometry interpretWord(const Word& word, const TurtleSettings& settings, TurtleStats* stats = nullptr);

}  // namespace lancer::lsystem
