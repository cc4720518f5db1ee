// Solid: a closed shape that lists where a ray crosses its boundary, in order, and
// whether each crossing enters or leaves it. CSG (plugin csg) combines these lists
// with the seed's Roth-diagram rules (3.4.3); any closed shape (sphere, box, closed
// mesh, quadric, torus, ...) can be a CSG leaf by implementing this interface.
// Everything is in double: coincident faces of CSG operands are decided on these values.
#pragma once
#include <vector>

#include "core/geometry/shape.h"

namespace lancer {

struct Crossing {
  double t = 0;        // ray parameter: origin + t * direction
  bool entering = false;  // outside -> inside at this crossing
  Vec3d normal;        // unit outward normal of the solid there
  uint32_t primId = 0;
  Vec2f uv;
};

class Solid {
 public:
  virtual ~Solid() = default;
  // Appends every crossing with tMin < t < tMax, sorted by t. A ray that starts inside
  // has an exiting crossing first. Tangent touches may be reported as an entering and an
  // exiting crossing at the same t, or not at all.
  virtual void crossings(const Vec3d& origin, const Vec3d& direction, double tMin, double tMax,
                         std::vector<Crossing>& out) const = 0;
  // Bounds of the solid, in world space.
  virtual void solidBounds(Vec3d& lower, Vec3d& upper) const = 0;
  // The shading data at a crossing, as surfaceHit() gives it for a direct hit.
  virtual SurfaceHit crossingHit(const Vec3d& origin, const Vec3d& direction, const Crossing& c) const = 0;
};

}  // namespace lancer
