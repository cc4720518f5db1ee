// The engine's thin interface to Embree 3. Everything that names an rtc* function
// lives here and in embree_scene.cpp, so a move to Embree 4 touches these two files.
#pragma once
#include <embree3/rtcore.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/geometry/accelerator.h"
#include "core/geometry/ray.h"

namespace lancer {

class Transform;

// Callbacks of a user-geometry shape (spheres, and the plugins' quadrics, CSG, ...).
// intersect() must only accept hits with ray.tMin < t < hit.t and, when it does,
// update hit (t, primId, u, v, ng) and return true.
class UserGeometry {
 public:
  virtual ~UserGeometry() = default;
  virtual void bounds(uint32_t primId, Vec3f& lower, Vec3f& upper) const = 0;
  virtual bool intersect(uint32_t primId, const Ray& ray, RayHit& hit) const = 0;
  virtual bool occluded(uint32_t primId, const Ray& ray) const;  // default: intersect()
};

// Embree's native curves (core/geometry/curves.h has their maths and hit construction).
// The basis: how a segment's control points make the centre line (linear: 2 points;
// the cubics: 4). The type: how a radius makes a surface of it: a tube (round), a ribbon
// that always faces the ray (flat), or a ribbon turned by per-point normals
// (normal-oriented; cubic bases only).
enum class CurveBasis { Linear, Bezier, BSpline, CatmullRom };
enum class CurveType { Round, Flat, NormalOriented };

// A control point and its radius, as Embree reads them (RTC_FORMAT_FLOAT4).
struct CurveVertex {
  Vec3f p;
  float radius = 0;
};
static_assert(sizeof(CurveVertex) == 4 * sizeof(float), "CurveVertex must be Embree's FLOAT4");

class EmbreeScene final : public Accelerator {
 public:
  // robust: RTC_SCENE_FLAG_ROBUST (watertight-er triangle tests, some cost).
  explicit EmbreeScene(bool robust = false);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Returns the geometry id. Buffers are copied into Embree-owned storage.
  uint32_t addTriangles(const std::vector<Vec3f>& positions, const std::vector<uint32_t>& indices,
                        uint32_t mask);
  uint32_t addUserGeometry(const UserGeometry* geometry, uint32_t primitiveCount, uint32_t mask);
  // One Embree curve geometry: segmentStarts[k] is the index in controlPoints of segment
  // k's first control point (the segment reads 2 points for Linear, 4 for the cubics);
  // RayHit::primId of a hit is k and RayHit::u the parameter in that segment, in [0, 1].
  // normals: one per control point, required by NormalOriented and refused otherwise.
  // Embree interpolates what it is given: Catmull-Rom passes through the middle two of
  // its four points only, and a strand that must reach its end points needs them
  // duplicated by the shape that builds it (curves.h, catmullRomWithEnds).
  // Round curves are one-sided: a hit from inside a tube (the ray leaving it) is dropped
  // by a filter, so that rays leaving a strand do not meet its own back wall.
  uint32_t addCurves(CurveBasis basis, CurveType type, const std::vector<CurveVertex>& controlPoints,
                     const std::vector<uint32_t>& segmentStarts, const std::vector<Vec3f>* normals,
                     uint32_t mask);

  // Instances (single level: a prototype holds no instances). A prototype is an
  // EmbreeScene of its own on this scene's device: shapes attach to it as to any scene,
  // commit() it, then place it here any number of times with addInstance. A hit on an
  // instance reports RayHit::instId = the instance's geometry id here, and geomId,
  // primId, u, v, t as in the prototype, with ng in the prototype's space.
  std::unique_ptr<EmbreeScene> newPrototype() const;
  uint32_t addInstance(const EmbreeScene& prototype, const Transform& toWorld, uint32_t mask);

  void commit();
  bool committed() const { return committed_; }
  // The bounds of everything attached (after commit); lower > upper when it is empty.
  void bounds(Vec3f& lower, Vec3f& upper) const;

  // Closest hit; false on a miss. The ray must be valid (isValidRay).
  bool intersect(const Ray& ray, RayHit& hit) const override;
  // Any hit in (tMin, tMax).
  bool occluded(const Ray& ray) const override;
  // rtcIntersect16, with the coherent-rays hint; hits identical to intersect()'s.
  void intersectPacket(const Ray* rays, int count, RayHit* hits, bool* found) const override;
  std::string describe() const override { return robust_ ? "embree (robust)" : "embree"; }

  // A curve's centre and radius at u of segment primId, and their derivative d/du, from
  // Embree's own buffers (rtcInterpolate1): {x, y, z, radius} each. For tests of curves.h.
  void interpolateCurve(uint32_t geomId, uint32_t primId, float u, float value[4], float derivative[4]) const;

  // What Embree holds on this scene's device (prototypes included): bytes allocated now,
  // and the most at any time (BVHs, geometry buffers), from its memory monitor.
  int64_t memoryBytes() const;
  int64_t peakMemoryBytes() const;

  RTCDevice device() const;
  RTCScene handle() const { return scene_; }
  bool robust() const { return robust_; }

 private:
  struct Device;
  explicit EmbreeScene(std::shared_ptr<Device> device, bool robust);

  std::shared_ptr<Device> device_;  // shared with the prototypes made from this scene
  RTCScene scene_ = nullptr;
  bool robust_ = false;
  bool committed_ = false;
  bool isPrototype_ = false;
};

}  // namespace lancer
