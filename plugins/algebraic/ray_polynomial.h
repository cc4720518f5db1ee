// The univariate polynomial p(s) = F(o + s d) of a ray, for a polynomial surface given
// by its terms a x^i y^j z^k, and for the torus in closed form. Templated on the number
// type (the float control of the tests runs exactly this code).
//
// Terms: each power (o_x + s d_x)^i is expanded binomially, sum_m C(i,m) o_x^(i-m) d_x^m s^m,
// the three expansions of a term are multiplied as polynomials and scaled by a. Alongside,
// the same expansion of |a|, |o|, |d| gives mag_m, the sum of the magnitudes of every
// product that went into coefficient m: the scale of its rounding error, which the root
// finder's error bound needs (poly::errorBound).
#pragma once
#include <cmath>
#include <vector>

#include "core/math/vec.h"
#include "plugins/algebraic/polynomial.h"

namespace lancer {

struct Term {
  double a = 0;
  int i = 0, j = 0, k = 0;
};

// c and mag receive degree + 1 coefficients each.
template <typename T>
inline void expandTerms(const std::vector<Term>& terms, int degree, const Vec3<T>& o, const Vec3<T>& d, T* c,
                        T* mag) {
  using poly::kMaxDegree;
  using Table = T[kMaxDegree + 1][kMaxDegree + 1];
  Table px, py, pz, ax, ay, az;  // (o + s d)^k per axis, and the same of |o|, |d|
  poly::binomialPowers(o.x, d.x, degree, px);
  poly::binomialPowers(o.y, d.y, degree, py);
  poly::binomialPowers(o.z, d.z, degree, pz);
  poly::binomialPowers(std::abs(o.x), std::abs(d.x), degree, ax);
  poly::binomialPowers(std::abs(o.y), std::abs(d.y), degree, ay);
  poly::binomialPowers(std::abs(o.z), std::abs(d.z), degree, az);
  for (int m = 0; m <= degree; ++m) c[m] = mag[m] = 0;
  for (const Term& term : terms) {
    // (x part) * (y part), degree i + j, then * (z part), degree i + j + k.
    T xy[kMaxDegree + 1] = {}, axy[kMaxDegree + 1] = {};
    for (int p = 0; p <= term.i; ++p)
      for (int q = 0; q <= term.j; ++q) {
        xy[p + q] += px[term.i][p] * py[term.j][q];
        axy[p + q] += ax[term.i][p] * ay[term.j][q];
      }
    T a = T(term.a), aa = std::abs(a);
    for (int p = 0; p <= term.i + term.j; ++p)
      for (int q = 0; q <= term.k; ++q) {
        c[p + q] += a * (xy[p] * pz[term.k][q]);
        mag[p + q] += aa * (axy[p] * az[term.k][q]);
      }
  }
}

// The torus (x^2 + y^2 + z^2 + R^2 - r^2)^2 - 4 R^2 (x^2 + y^2) = 0 along o + s d: with
// |p|^2 = A s^2 + B s + C and x^2 + y^2 = a s^2 + b s + c, and E = C + R^2 - r^2,
//   (A s^2 + B s + E)^2 - 4 R^2 (a s^2 + b s + c)
//   = A^2 s^4 + 2AB s^3 + (B^2 + 2AE - 4R^2 a) s^2 + (2BE - 4R^2 b) s + E^2 - 4R^2 c.
// The same polynomial as expandTerms of the torus's ten terms (tested), in fewer operations.
template <typename T>
inline void torusQuartic(T R, T r, const Vec3<T>& o, const Vec3<T>& d, T* c, T* mag) {
  T A = dot(d, d), B = 2 * dot(o, d), C = dot(o, o), k = R * R - r * r, E = C + k;
  T a = d.x * d.x + d.y * d.y, b = 2 * (o.x * d.x + o.y * d.y), cc = o.x * o.x + o.y * o.y;
  T R4 = 4 * R * R;
  c[4] = A * A;
  c[3] = 2 * A * B;
  c[2] = B * B + 2 * A * E - R4 * a;
  c[1] = 2 * B * E - R4 * b;
  c[0] = E * E - R4 * cc;
  // Magnitudes: the same with every sign made positive.
  T Bm = 2 * (std::abs(o.x * d.x) + std::abs(o.y * d.y) + std::abs(o.z * d.z));
  T bm = 2 * (std::abs(o.x * d.x) + std::abs(o.y * d.y)), Em = C + std::abs(k);
  mag[4] = A * A;
  mag[3] = 2 * A * Bm;
  mag[2] = Bm * Bm + 2 * A * Em + R4 * a;
  mag[1] = 2 * Bm * Em + R4 * bm;
  mag[0] = Em * Em + R4 * cc;
}

// The torus's ten terms, for the "algebraic" form of the same surface.
inline std::vector<Term> torusTerms(double R, double r) {
  double k = R * R - r * r;
  return {{1, 4, 0, 0}, {1, 0, 4, 0}, {1, 0, 0, 4}, {2, 2, 2, 0}, {2, 2, 0, 2}, {2, 0, 2, 2},
          {2 * k - 4 * R * R, 2, 0, 0}, {2 * k - 4 * R * R, 0, 2, 0}, {2 * k, 0, 0, 2}, {k * k, 0, 0, 0}};
}

}  // namespace lancer
