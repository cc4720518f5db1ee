// The engine's thin interface to Embree 3. Everything that names an rtc* function
// lives here and in embree_scene.cpp, so a move to Embree 4 touches these two files.
#pragma once
#include <embree3/rtcore.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/accelerator.h"
#include "core/geometry/ray.h"

namespace lancer {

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
  void commit();

  // Closest hit; false on a miss. The ray must be valid (isValidRay).
  bool intersect(const Ray& ray, RayHit& hit) const override;
  // Any hit in (tMin, tMax).
  bool occluded(const Ray& ray) const override;
  std::string describe() const override { return robust_ ? "embree (robust)" : "embree"; }

  RTCDevice device() const { return device_; }
  RTCScene handle() const { return scene_; }
  bool robust() const { return robust_; }

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  bool robust_ = false;
  std::string lastError_;
};

}  // namespace lancer
