// Floating-point error bounds for spawned rays (Higham's gamma_n, as pbrt uses it).
//
// A hit point computed in float carries a rounding error bounded per component by
// pError. A ray spawned there must start outside that error box, on the side it is
// leaving towards, or it may re-hit the surface it starts on (shadow acne, self-hits).
// offsetRayOrigin moves the point along the geometric normal by just enough:
// d = |n| . pError (the box's extent along n), then one ulp more away from the surface
// so that rounding of the addition itself cannot bring it back.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "core/math/vec.h"

namespace lancer {

constexpr float kMachineEpsilon = std::numeric_limits<float>::epsilon() * 0.5f;

// gamma(n) = n eps / (1 - n eps): the bound on the relative error of n float operations.
constexpr float gamma(int n) { return (n * kMachineEpsilon) / (1 - n * kMachineEpsilon); }

inline uint32_t floatToBits(float f) { uint32_t u; std::memcpy(&u, &f, 4); return u; }
inline float bitsToFloat(uint32_t u) { float f; std::memcpy(&f, &u, 4); return f; }

inline float nextFloatUp(float v) {
  if (std::isinf(v) && v > 0) return v;
  if (v == -0.f) v = 0.f;
  uint32_t ui = floatToBits(v);
  ui = v >= 0 ? ui + 1 : ui - 1;
  return bitsToFloat(ui);
}

inline float nextFloatDown(float v) {
  if (std::isinf(v) && v < 0) return v;
  if (v == 0.f) v = -0.f;
  uint32_t ui = floatToBits(v);
  ui = v > 0 ? ui - 1 : ui + 1;
  return bitsToFloat(ui);
}

// The origin of a ray leaving point p (error box pError, geometric normal n) in direction w.
inline Vec3f offsetRayOrigin(const Vec3f& p, const Vec3f& pError, const Vec3f& n, const Vec3f& w) {
  float d = dot(abs(n), pError);
  Vec3f offset = n * d;
  if (dot(w, n) < 0) offset = -offset;
  Vec3f po = p + offset;
  for (int i = 0; i < 3; ++i) {
    if (offset[i] > 0) po[i] = nextFloatUp(po[i]);
    else if (offset[i] < 0) po[i] = nextFloatDown(po[i]);
  }
  return po;
}

}  // namespace lancer
