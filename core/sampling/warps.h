// Warps of the unit square to directions, each with its density in solid angle, for the
// path integrator's BSDF and light sampling. Directions are in a local frame with +z the
// normal unless a function says otherwise.
#pragma once
#include <cmath>

#include "core/math/vec.h"
#include "core/sampling/sample_stream.h"

namespace lancer {

// Cosine-weighted hemisphere about +z (Malley's method on the polar map of the disk,
// r = sqrt(u.x), phi = 2 pi u.y): pdf cos / pi.
inline Vec3f squareToCosineHemisphere(Vec2f u) {
  float r = std::sqrt(u.x), phi = 2 * kPi * u.y;
  float z = std::sqrt(std::max(0.0f, 1 - u.x));
  return {r * std::cos(phi), r * std::sin(phi), z};
}
inline float cosineHemispherePdf(float cosTheta) {
  return cosTheta > 0 ? cosTheta * kInvPi : 0.0f;
}

// Uniform sphere: pdf 1 / (4 pi).
inline Vec3f squareToUniformSphere(Vec2f u) {
  float z = 1 - 2 * u.x;
  float r = std::sqrt(std::max(0.0f, 1 - z * z));
  float phi = 2 * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}
constexpr float kUniformSpherePdf = 0.25f * kInvPi;

// A lobe cos^n about +z: pdf (n + 1) / (2 pi) cos^n (the Phong lobe's exact sampler).
inline Vec3f squareToCosinePower(Vec2f u, float n) {
  float cosTheta = std::pow(1 - u.x, 1 / (n + 1));
  float sinTheta = std::sqrt(std::max(0.0f, 1 - cosTheta * cosTheta));
  float phi = 2 * kPi * u.y;
  return {sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta};
}
inline float cosinePowerPdf(float cosTheta, float n) {
  return cosTheta > 0 ? (n + 1) * (0.5f * kInvPi) * std::pow(cosTheta, n) : 0.0f;
}

// A local frame around a unit normal: toLocal/toWorld of directions.
struct Frame {
  Vec3f s, t, n;
  explicit Frame(const Vec3f& normal) : n(normal) { orthonormalBasis(normal, s, t); }
  Vec3f toLocal(const Vec3f& v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
  Vec3f toWorld(const Vec3f& v) const { return s * v.x + t * v.y + n * v.z; }
};

// The power heuristic (beta = 2) of Veach: the weight of a sample drawn with density a
// against a competing strategy of density b.
inline float powerHeuristic(float a, float b) {
  if (std::isinf(a)) return 1;
  float a2 = a * a, b2 = b * b;
  return a2 + b2 > 0 ? a2 / (a2 + b2) : 0.0f;
}

inline float luminance(const Color& c) {
  return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
}

}  // namespace lancer
