// Bicubic Bezier patches in double precision: evaluation, de Casteljau subdivision,
// bounding spheres and the Newton solve of ray = patch. Header-only, so that the tests
// and the benchmarks evaluate exactly the surface the plugin intersects.
//
// A patch is 16 control points P[4 j + i], given row by row: i = 0..3 runs along u within a
// row, the rows j = 0..3 advance in v (so P[0], P[3], P[12], P[15] are the corners at
// (u, v) = (0,0), (1,0), (0,1), (1,1)), and
//     P(u, v) = sum_j sum_i B_i(u) B_j(v) P[4 j + i],   B_k(t) = C(3,k) t^k (1 - t)^(3 - k).
// With this order the Newell tea set's dP/du x dP/dv points out of the teapot.
// The Bernstein weights are non-negative and sum to one, so the surface lies in the convex
// hull of its control points (the bounds given to Embree, and every bounding sphere), and
// evaluating it in double is backward stable: the computed point is within
// ~16 eps_d max|P_ij| of the exact P(u, v).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/math/vec.h"

namespace lancer::bezier {

using Patch = std::array<Vec3d, 16>;

// Cubic Bernstein weights and their first derivatives at t.
inline void bernstein(double t, double b[4], double db[4]) {
  double s = 1 - t;
  b[0] = s * s * s;
  b[1] = 3 * t * s * s;
  b[2] = 3 * t * t * s;
  b[3] = t * t * t;
  db[0] = -3 * s * s;
  db[1] = 3 * s * s - 6 * t * s;
  db[2] = 6 * t * s - 3 * t * t;
  db[3] = 3 * t * t;
}

struct Eval {
  Vec3d p, du, dv;
};

inline Eval evaluate(const Patch& P, double u, double v) {
  double bu[4], dbu[4], bv[4], dbv[4];
  bernstein(u, bu, dbu);
  bernstein(v, bv, dbv);
  Eval e;
  for (int j = 0; j < 4; ++j) {
    // Row j's curve in u, then its weight in v.
    Vec3d row, rowDu;
    for (int i = 0; i < 4; ++i) {
      row += P[4 * j + i] * bu[i];
      rowDu += P[4 * j + i] * dbu[i];
    }
    e.p += row * bv[j];
    e.du += rowDu * bv[j];
    e.dv += row * dbv[j];
  }
  return e;
}

inline Vec3d point(const Patch& P, double u, double v) {
  return evaluate(P, u, v).p;
}

// Second derivatives of the cubic Bernstein weights at t.
inline void bernstein2(double t, double d2b[4]) {
  double s = 1 - t;
  d2b[0] = 6 * s;
  d2b[1] = 18 * t - 12;
  d2b[2] = 6 - 18 * t;
  d2b[3] = 6 * t;
}

// The first and second partial derivatives at (u, v): P_u, P_v, P_uu, P_uv, P_vv.
struct Eval2 {
  Vec3d du, dv, duu, duv, dvv;
};

inline Eval2 evaluate2(const Patch& P, double u, double v) {
  double bu[4], dbu[4], d2bu[4], bv[4], dbv[4], d2bv[4];
  bernstein(u, bu, dbu);
  bernstein(v, bv, dbv);
  bernstein2(u, d2bu);
  bernstein2(v, d2bv);
  Eval2 e;
  for (int j = 0; j < 4; ++j) {
    Vec3d row, rowDu, rowDuu;
    for (int i = 0; i < 4; ++i) {
      row += P[4 * j + i] * bu[i];
      rowDu += P[4 * j + i] * dbu[i];
      rowDuu += P[4 * j + i] * d2bu[i];
    }
    e.du += rowDu * bv[j];
    e.dv += row * dbv[j];
    e.duu += rowDuu * bv[j];
    e.duv += rowDu * dbv[j];
    e.dvv += row * d2bv[j];
  }
  return e;
}

// de Casteljau at t = 1/2 of the cubic a0..a3 (stride apart in `in`): left and right halves.
inline void splitCurve(const Vec3d* in, int stride, Vec3d* lo, Vec3d* hi) {
  Vec3d a0 = in[0], a1 = in[stride], a2 = in[2 * stride], a3 = in[3 * stride];
  Vec3d b0 = (a0 + a1) * 0.5, b1 = (a1 + a2) * 0.5, b2 = (a2 + a3) * 0.5;
  Vec3d c0 = (b0 + b1) * 0.5, c1 = (b1 + b2) * 0.5;
  Vec3d d0 = (c0 + c1) * 0.5;
  lo[0] = a0;
  lo[stride] = b0;
  lo[2 * stride] = c0;
  lo[3 * stride] = d0;
  hi[0] = d0;
  hi[stride] = c1;
  hi[2 * stride] = b2;
  hi[3 * stride] = a3;
}

// The four quarters of a patch: child 2 a + b covers u in [a/2, (a+1)/2], v in [b/2, (b+1)/2].
inline void split4(const Patch& P, Patch out[4]) {
  Patch uLo, uHi;
  for (int j = 0; j < 4; ++j) splitCurve(&P[4 * j], 1, &uLo[4 * j], &uHi[4 * j]);  // rows: along u
  for (int i = 0; i < 4; ++i) {
    splitCurve(&uLo[i], 4, &out[0][i], &out[1][i]);  // columns: along v
    splitCurve(&uHi[i], 4, &out[2][i], &out[3][i]);
  }
}

// A sphere around the 16 control points (hence around the patch): the centre of their
// box or their centroid, whichever gives the smaller radius.
inline void boundingSphere(const Patch& P, Vec3d& centre, double& radius) {
  Vec3d lo = P[0], hi = P[0], mean;
  for (const Vec3d& p : P) {
    lo = min(lo, p);
    hi = max(hi, p);
    mean += p;
  }
  mean = mean / 16.0;
  Vec3d box = (lo + hi) * 0.5;
  double rBox = 0, rMean = 0;
  for (const Vec3d& p : P) {
    rBox = std::max(rBox, length(p - box));
    rMean = std::max(rMean, length(p - mean));
  }
  if (rBox <= rMean) {
    centre = box;
    radius = rBox;
  } else {
    centre = mean;
    radius = rMean;
  }
}

// Newton's method on F(u, v, t) = P(u, v) - (o + t d) = 0, the Jacobian's columns being
// dP/du, dP/dv and -d (3 equations, 3 unknowns, solved by Cramer's rule). Iterates are
// clamped to [uLo, uHi] x [vLo, vHi]: a root outside that box makes the iteration stall on
// its border, so it does not converge and is rejected (the neighbouring sub-patch whose
// sphere the ray also crosses finds it); a root found inside is a true intersection.
// A side of the box on a collapsed edge (bit 0: u = uLo, 1: u = uHi, 2: v = vLo, 3: v = vHi
// of `soft`) is not clamped onto but approached: a step beyond it goes three quarters of
// the way there. On such an edge one derivative vanishes and the Jacobian is singular, so an
// iterate clamped onto it would stay there; near a pole (the teapot's knob) the first step
// from a leaf's centre overshoots the edge whenever the ray passes within ~h^2 of the pole.
// Stops once |F| <= tightTol; converged when |F| <= looseTol at the end.
struct NewtonResult {
  double u = 0, v = 0, t = 0, residual = 0;
  int iterations = 0;
  bool converged = false;
};

// One coordinate's step kept in [lo, hi]; `clamped` tells whether a hard side stopped it.
inline double boxStep(double x, double dx, double lo, double hi, bool softLo, bool softHi, bool& clamped) {
  double y = x + dx;
  if (y < lo) {
    clamped |= !softLo;
    return softLo ? lo + 0.25 * (x - lo) : lo;
  }
  if (y > hi) {
    clamped |= !softHi;
    return softHi ? hi - 0.25 * (hi - x) : hi;
  }
  return y;
}

// Gives up early when the iteration has stalled: clamped on the box twice running (the root
// is outside), or the residual not shrinking any more after the second step (Newton started
// this close converges quadratically, so a flat residual means no root nearby).
inline NewtonResult newton(const Patch& P, const Vec3d& o, const Vec3d& d, double u, double v, double t,
                           double uLo, double uHi, double vLo, double vHi, int iterations, double tightTol,
                           double looseTol, unsigned soft = 0) {
  NewtonResult r;
  bool clampedBefore = false;
  double previous = std::numeric_limits<double>::infinity();
  for (int k = 0;; ++k) {
    Eval e = evaluate(P, u, v);
    Vec3d f = e.p - (o + d * t);
    r.residual = length(f);
    if (!(r.residual > tightTol) || k == iterations) break;
    if (k >= 2 && !(r.residual < 0.5 * previous)) break;
    previous = r.residual;
    r.iterations = k + 1;
    Vec3d c = -d;
    Vec3d bxc = cross(e.dv, c);
    double det = dot(e.du, bxc);
    if (!(std::abs(det) > 0) || !std::isfinite(det)) break;
    Vec3d rhs = -f;
    double du = dot(rhs, bxc) / det;
    double dv = dot(e.du, cross(rhs, c)) / det;
    double dt = dot(e.du, cross(e.dv, rhs)) / det;
    if (!std::isfinite(du) || !std::isfinite(dv) || !std::isfinite(dt)) break;
    bool clamped = false;
    u = boxStep(u, du, uLo, uHi, soft & 1, soft & 2, clamped);
    v = boxStep(v, dv, vLo, vHi, soft & 4, soft & 8, clamped);
    t += dt;
    if (clamped && clampedBefore) {
      r.residual = length(evaluate(P, u, v).p - (o + d * t));
      break;
    }
    clampedBefore = clamped;
  }
  r.u = u;
  r.v = v;
  r.t = t;
  r.converged = std::isfinite(r.residual) && r.residual <= looseTol && std::isfinite(t);
  return r;
}

// Which edges of a patch collapse to a point (bits as newton's `soft`: u = 0, u = 1, v = 0, v = 1).
inline unsigned collapsedEdges(const Patch& P, double tolerance) {
  auto same = [&](int a, int stride) {
    for (int k = 1; k < 4; ++k)
      if (length(P[a + k * stride] - P[a]) > tolerance) return false;
    return true;
  };
  return (same(0, 4) ? 1u : 0u) | (same(3, 4) ? 2u : 0u) | (same(0, 1) ? 4u : 0u) | (same(12, 1) ? 8u : 0u);
}

// The unit normal dP/du x dP/dv. Where it vanishes or is unreliable (a collapsed edge, as
// at the teapot's lid knob and bottom, where one derivative is zero along a whole edge),
// the normal of a parameter moved towards the patch centre by delta = 1e-6, 1e-4, 1e-2
// is used: next to a collapsed edge dP/dv ~ u d2P/dudv, so the normal there converges to
// the limit normal at the edge, within O(delta). `scale` is the patch size (its
// bounding-sphere radius). Never NaN: the last resort is the normal of the diagonals.
inline Vec3d normal(const Patch& P, double u, double v, double scale) {
  auto reliable = [&](const Eval& e, Vec3d& n) {
    n = cross(e.du, e.dv);
    double lu = length(e.du), lv = length(e.dv), ln = length(n);
    return lu > 1e-7 * scale && lv > 1e-7 * scale && ln > 1e-7 * lu * lv && std::isfinite(ln);
  };
  Vec3d n;
  if (reliable(evaluate(P, u, v), n)) return normalize(n);
  for (double delta : {1e-6, 1e-4, 1e-2}) {
    double us = u + (u <= 0.5 ? delta : -delta), vs = v + (v <= 0.5 ? delta : -delta);
    if (reliable(evaluate(P, us, vs), n)) return normalize(n);
  }
  n = cross(P[15] - P[0], P[12] - P[3]);
  if (length(n) > 0 && std::isfinite(length(n))) return normalize(n);
  return {0, 0, 1};
}

}  // namespace lancer::bezier
