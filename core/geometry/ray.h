// Rays and the raw hit record that the Embree layer returns.
#pragma once
#include <cstdint>
#include <limits>

#include "core/math/vec.h"

namespace lancer {

// Visibility masks: each object carries the bits of the rays that may see it.
enum RayMask : uint32_t {
  kCameraRayMask = 1u << 0,     // camera rays (objects with visible_to_camera)
  kShadowRayMask = 1u << 1,     // shadow rays (objects with casts_shadows)
  kSecondaryRayMask = 1u << 2,  // reflected, refracted and transparency rays (every object)
};

// The medium a ray travels in: an index into the scene's media (Scene::medium), 0 for
// vacuum. An index rather than a pointer costs the Ray 4 bytes (36 -> 40) instead of 12;
// scenes without media never read it.
using MediumId = uint32_t;
constexpr MediumId kVacuum = 0;

struct Ray {
  Vec3f origin;
  Vec3f direction;  // need not be unit length for shadow rays (then tMax is 1)
  float tMin = 0.0f;
  float tMax = std::numeric_limits<float>::infinity();
  uint32_t mask = kCameraRayMask;
  MediumId medium = kVacuum;  // set and read only by integrators that track media
};
static_assert(sizeof(Ray) == 40, "keep the Ray small: it is copied for every segment");

// The rays through the neighbouring pixels (one pixel right: x, one pixel down: y),
// carried beside a camera ray and through its mirror and refraction bounces (Igehy's
// ray differentials) so that a hit knows the footprint of its pixel. Directions are unit.
struct RayDifferential {
  bool valid = false;
  Vec3f xOrigin, xDirection, yOrigin, yDirection;
};

// What Embree reports for the closest hit: which primitive, where along the ray and
// where on the primitive. Shapes turn it into a SurfaceHit.
struct RayHit {
  float t = 0;
  uint32_t geomId = ~0u;
  uint32_t primId = ~0u;
  float u = 0, v = 0;  // Embree's barycentric (or shape-defined) coordinates
  Vec3f ng;            // unnormalised geometric normal as Embree reports it
  // On an instance: the instance's geometry id, and then geomId, primId, u, v and ng are
  // those in the instanced prototype (ng in its space). kNoInstance otherwise.
  uint32_t instId = kNoInstance;
  static constexpr uint32_t kNoInstance = ~0u;
};

// A ray is valid for Embree when its numbers are finite and its interval non-empty;
// Embree 3 has undefined behaviour otherwise, so invalid rays are counted and dropped.
inline bool isValidRay(const Ray& r) {
  // Every ray passes here: one test for the six coordinates on the common path (a sum is
  // finite only if each term is), the exact one only when the sum is not (or overflows).
  const Vec3f &o = r.origin, &d = r.direction;
  bool finite = std::isfinite(o.x + o.y + o.z + d.x + d.y + d.z) || (isFinite(o) && isFinite(d));
  return finite && !isBlack(d) && r.tMin >= 0 && !(r.tMax < r.tMin) && !std::isnan(r.tMax);
}

}  // namespace lancer
