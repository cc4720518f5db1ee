// Packed3: a Vec3f held in one SSE register (the GCC/Clang vector extension; the fourth
// lane is unused), so that the three components' arithmetic is one instruction each.
// For the few hot paths that run once per camera ray (the mesh's surfaceHit). Every lane
// performs exactly the operations of the Vec3f code in the same order (dot sums x, y
// then z), so results are bit-identical to it: there is no FMA and no reassociation.
#pragma once
#include <cmath>
#include <cstdint>

#include "core/math/vec.h"

namespace lancer {

typedef float Packed3 __attribute__((vector_size(16)));

inline Packed3 pack(const Vec3f& v) {
  return Packed3{v.x, v.y, v.z, 0};
}
inline Vec3f unpack(Packed3 v) {
  return {v[0], v[1], v[2]};
}
inline Packed3 splat(float s) {
  return Packed3{s, s, s, s};
}

inline float dot(Packed3 a, Packed3 b) {
  Packed3 m = a * b;
  return (m[0] + m[1]) + m[2];
}
inline Packed3 cross(Packed3 a, Packed3 b) {
  Packed3 aYzx = __builtin_shufflevector(a, a, 1, 2, 0, 3), aZxy = __builtin_shufflevector(a, a, 2, 0, 1, 3);
  Packed3 bYzx = __builtin_shufflevector(b, b, 1, 2, 0, 3), bZxy = __builtin_shufflevector(b, b, 2, 0, 1, 3);
  return aYzx * bZxy - aZxy * bYzx;
}
inline Packed3 abs(Packed3 a) {
  typedef int32_t Mask __attribute__((vector_size(16)));
  return Packed3(Mask(a) & Mask{0x7fffffff, 0x7fffffff, 0x7fffffff, 0x7fffffff});
}
// v / |v|, or zero when |v| is not positive (as the scalar code guards it).
inline Packed3 normalizeOrZero(Packed3 v) {
  float len = std::sqrt(dot(v, v));
  return len > 0 ? v / splat(len) : splat(0);
}

}  // namespace lancer
