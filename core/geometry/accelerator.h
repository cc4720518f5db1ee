// Accelerator: what integrators trace rays against. Embree (EmbreeScene) is the
// default; plugins provide others ("accelerator": {"type": "bvh"}) so that the seed's
// structures (BVH with Kajiya slabs, octree, uniform grid) run on the same engine,
// scenes and rays. An accelerator plugin builds itself from the built Scene: every
// object's triangles (Shape::triangleMesh()) or user primitives (Shape::userGeometry()),
// with the object's visibility mask; RayHit::geomId is the object's index.
#pragma once
#include <string>

#include "core/geometry/ray.h"

namespace lancer {

struct Scene;

class Accelerator {
 public:
  virtual ~Accelerator() = default;
  // Called once, after every object has been built (plugin accelerators only).
  virtual void build(const Scene&) {}
  // Closest hit in (tMin, tMax); false on a miss. The ray must be valid (isValidRay).
  virtual bool intersect(const Ray& ray, RayHit& hit) const = 0;
  // Any hit in (tMin, tMax).
  virtual bool occluded(const Ray& ray) const = 0;
  // The closest hits of count <= kPacketSize rays at once (coherent rays, such as a block of
  // camera rays, share the traversal): found[k] as intersect(rays[k], hits[k]) returns; a ray
  // that is not valid (isValidRay) is not traced and not found. The default traces them one
  // by one.
  static constexpr int kPacketSize = 16;
  virtual void intersectPacket(const Ray* rays, int count, RayHit* hits, bool* found) const;
  virtual std::string describe() const = 0;
};

}  // namespace lancer
