// Mirror reflection and Snell-Descartes refraction of directions (seed 3.4.1).
//
// The seed writes them with V' = V / |V.N|: R = V' + 2N and
// P = (N + V') / sqrt(n^2 |V'|^2 - |V' + N|^2) - N. The forms below are the same laws
// for unit vectors pointing away from the surface (wo), which avoid the division by
// V.N that the seed's form needs at grazing angles.
#pragma once
#include <algorithm>
#include <cmath>

#include "core/math/vec.h"

namespace lancer {

// wo mirrored about n (both unit; the result is unit).
inline Vec3f reflectDirection(const Vec3f& wo, const Vec3f& n) { return n * (2 * dot(n, wo)) - wo; }

// Refracts wo (unit, on the side of the unit normal n) through the interface with
// relative index eta = n_incident / n_transmitted: sin(theta_t) = eta sin(theta_i).
// Returns false under total internal reflection (eta sin(theta_i) >= 1).
inline bool refractDirection(const Vec3f& wo, const Vec3f& n, float eta, Vec3f& wt) {
  float cosI = dot(n, wo);
  float sin2T = eta * eta * std::max(0.0f, 1 - cosI * cosI);
  if (sin2T >= 1) return false;
  float cosT = std::sqrt(1 - sin2T);
  wt = -wo * eta + n * (eta * cosI - cosT);
  return true;
}

}  // namespace lancer
