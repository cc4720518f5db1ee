// The numerically stable quadratic formula.
//
// The textbook roots (-b +- sqrt(b^2 - 4ac)) / 2a lose all precision in the root
// where -b and the square root nearly cancel (b^2 >> |4ac|). Instead compute
// q = -(b + sign(b) sqrt(disc)) / 2, which adds quantities of the same sign, then
// t0 = q / a and t1 = c / q (Vieta: t0 t1 = c / a). The discriminant is computed
// in double by callers that work in double; a discriminant within rounding of zero
// (a tangent ray) gives a double root rather than a miss.
#pragma once
#include <cmath>
#include <limits>
#include <utility>

namespace lancer {

// Solves a t^2 + b t + c = 0. Returns false when there is no real root. On success
// t0 <= t1. a == 0 degenerates to the linear equation (both roots equal).
template <typename T>
inline bool solveQuadratic(T a, T b, T c, T& t0, T& t1) {
  if (a == 0) {
    if (b == 0) return false;
    t0 = t1 = -c / b;
    return true;
  }
  T disc = b * b - 4 * a * c;
  // Rounding in b*b and 4ac is bounded by a few ulps of their magnitude: a negative
  // discriminant smaller than that is a tangent, not a miss.
  T tolerance = 4 * std::numeric_limits<T>::epsilon() * (b * b + std::abs(4 * a * c));
  if (disc < 0) {
    if (disc < -tolerance) return false;
    disc = 0;
  }
  T root = std::sqrt(disc);
  T q = b < 0 ? T(-0.5) * (b - root) : T(-0.5) * (b + root);
  if (q == 0) {  // b == 0 and disc == 0: c == 0, the double root is at zero
    t0 = t1 = 0;
    return true;
  }
  t0 = q / a;
  t1 = c / q;
  if (t0 > t1) std::swap(t0, t1);
  return true;
}

}  // namespace lancer
