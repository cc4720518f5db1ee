// The object-space mathematics of the quadric shape, in double precision: the general
// quadric F(p) = 0, a ray's quadratic along it, and the list of places where a ray
// crosses the clipped surface (or the boundary of the clipped solid, when capped).
// Header-only so that tests and benchmarks can check it without the plugin library.
//
// Coefficient order (the scene's "coefficients" key uses the same order):
//   F(x,y,z) = A x^2 + B y^2 + C z^2 + D xy + E xz + F yz + G x + H y + I z + J
// The outward normal is grad F: the solid is {F <= 0}, its outside {F > 0}.
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/math/quadratic.h"
#include "core/math/vec.h"

namespace lancer::quadrics {

struct QuadricForm {
  double k[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};  // A..J

  double eval(const Vec3d& p) const {
    double xTerms = (k[0] * p.x + k[3] * p.y + k[4] * p.z + k[6]) * p.x;
    double yTerms = (k[1] * p.y + k[5] * p.z + k[7]) * p.y;
    return xTerms + yTerms + (k[2] * p.z + k[8]) * p.z + k[9];
  }
  // Sum of the absolute values of F's terms: |computed F - F| <= ~10 eps_double * this.
  double evalAbs(const Vec3d& p) const {
    Vec3d a = abs(p);
    return std::abs(k[0]) * a.x * a.x + std::abs(k[1]) * a.y * a.y + std::abs(k[2]) * a.z * a.z +
           std::abs(k[3]) * a.x * a.y + std::abs(k[4]) * a.x * a.z + std::abs(k[5]) * a.y * a.z +
           std::abs(k[6]) * a.x + std::abs(k[7]) * a.y + std::abs(k[8]) * a.z + std::abs(k[9]);
  }
  Vec3d gradient(const Vec3d& p) const {
    return {2 * k[0] * p.x + k[3] * p.y + k[4] * p.z + k[6], 2 * k[1] * p.y + k[3] * p.x + k[5] * p.z + k[7],
            2 * k[2] * p.z + k[4] * p.x + k[5] * p.y + k[8]};
  }
  // F(o + t d) = a t^2 + b t + c, with b = grad F(o) . d and c = F(o).
  void along(const Vec3d& o, const Vec3d& d, double& a, double& b, double& c) const {
    a = k[0] * d.x * d.x + k[1] * d.y * d.y + k[2] * d.z * d.z + k[3] * d.x * d.y + k[4] * d.x * d.z +
        k[5] * d.y * d.z;
    b = dot(gradient(o), d);
    c = eval(o);
  }
  // lambda with |F(p + s) - F(p) - grad F(p) . s| <= lambda |s|^2: half the Frobenius norm
  // of the Hessian [[2A, D, E], [D, 2B, F], [E, F, 2C]].
  double curvatureBound() const {
    return 0.5 * std::sqrt(4 * (k[0] * k[0] + k[1] * k[1] + k[2] * k[2]) +
                           2 * (k[3] * k[3] + k[4] * k[4] + k[5] * k[5]));
  }
};

// Where a ray meets the clipped quadric. code 0 is the quadric itself; 1 + 2 axis + side
// is a face of the bounds box (side 0: the min face, 1: the max face), used by caps.
struct Boundary {
  double t = 0;
  int code = 0;
  bool entering = false;  // into {F <= 0} (and into the box when capped)
};

inline int faceCode(int axis, int side) {
  return 1 + 2 * axis + side;
}

class ClippedQuadric {
 public:
  // clipped: the surface is cut by the box; capped: the solid {F <= 0} ∩ box, closed by the
  // box faces where they lie inside the quadric.
  ClippedQuadric() = default;
  ClippedQuadric(const QuadricForm& form, const Vec3d& lo, const Vec3d& hi, bool clipped, bool capped)
      : form_(form),
        lo_(lo),
        hi_(hi),
        center_((lo + hi) * 0.5),
        lambda_(form.curvatureBound()),
        clipped_(clipped || capped),
        capped_(capped) {}

  const QuadricForm& form() const { return form_; }
  const Vec3d& lower() const { return lo_; }
  const Vec3d& upper() const { return hi_; }
  bool capped() const { return capped_; }
  bool clipped() const { return clipped_; }

  // The real roots of F along o + t d, t0 <= t1. The ray is first moved to o' = o + tc d,
  // its point nearest the centre of the box: far origins (a camera 1e5 away) then do not
  // make c = F(o) huge, and b^2 - 4ac does not cancel catastrophically (pbrt's trick for
  // spheres, generalised). The stable quadratic avoids the other cancellation.
  // Returns 0 (no root), 1 (a linear equation, a == 0: one root) or 2; `a` gets the
  // leading coefficient and `c` the value F(o'), whose signs decide inside and outside.
  int roots(const Vec3d& o, const Vec3d& d, double& t0, double& t1, double& a, double& b, double& c) const {
    double dd = dot(d, d);
    double tc = dot(center_ - o, d) / dd;
    Vec3d os = o + d * tc;
    form_.along(os, d, a, b, c);
    if (!solveQuadratic(a, b, c, t0, t1)) return 0;
    t0 += tc;
    t1 += tc;
    return a == 0 ? 1 : 2;
  }

  bool inBox(const Vec3d& p) const {
    return p.x >= lo_.x && p.x <= hi_.x && p.y >= lo_.y && p.y <= hi_.y && p.z >= lo_.z && p.z <= hi_.z;
  }

  // Every place the ray (the whole line) crosses the surface (or the solid's boundary when
  // capped), sorted by t; returns how many (at most 4). Non-finite roots (a ~ 0: a ray
  // almost along a cylinder's or paraboloid's axis sends one root to infinity) are dropped.
  int boundaries(const Vec3d& o, const Vec3d& d, Boundary out[4]) const {
    double t0, t1, a, b, c;
    int n = roots(o, d, t0, t1, a, b, c);
    if (!capped_) {
      int count = 0;
      double ts[2] = {t0, t1};
      for (int i = 0; i < (n == 2 ? 2 : n); ++i) {
        if (!std::isfinite(ts[i]) || (i == 1 && ts[1] == ts[0])) continue;
        Vec3d p = o + d * ts[i];
        if (clipped_ && !inBox(p)) continue;  // clipped away: the next root may still count
        out[count++] = {ts[i], 0, dot(form_.gradient(p), d) < 0};
      }
      return count;
    }
    // Capped: inside-intervals of {F <= 0} along the line, intersected with the box's slab.
    double s0, s1;
    int f0, f1;
    if (!slab(o, d, s0, s1, f0, f1)) return 0;
    const double inf = std::numeric_limits<double>::infinity();
    double iv[2][2];
    int intervals = 0;
    if (n == 0) {
      if (c <= 0) iv[intervals][0] = -inf, iv[intervals++][1] = inf;  // inside along the whole line
    } else if (n == 1) {
      if (b > 0) {
        iv[intervals][0] = -inf, iv[intervals++][1] = t0;  // F = b t + c decreases backwards
      } else {
        iv[intervals][0] = t0, iv[intervals++][1] = inf;
      }
    } else if (a > 0) {
      iv[intervals][0] = t0, iv[intervals++][1] = t1;  // a convex parabola: inside between the roots
    } else if (t0 == t1) {
      iv[intervals][0] = -inf, iv[intervals++][1] = inf;  // a < 0 touching zero from below
    } else {
      iv[intervals][0] = -inf, iv[intervals++][1] = t0;
      iv[intervals][0] = t1, iv[intervals++][1] = inf;
    }
    int count = 0;
    for (int i = 0; i < intervals; ++i) {
      double e = std::max(iv[i][0], s0), x = std::min(iv[i][1], s1);
      if (!(e <= x)) continue;
      if (!std::isfinite(e) || !std::isfinite(x)) continue;  // cannot happen: the slab is finite
      out[count++] = {e, iv[i][0] > s0 ? 0 : f0, true};
      out[count++] = {x, iv[i][1] < s1 ? 0 : f1, false};
    }
    return count;
  }

  // The ray's parameter interval inside the box (inclusive), and the faces it enters and
  // leaves through. Axes the ray runs parallel to constrain only when the origin is outside.
  bool slab(const Vec3d& o, const Vec3d& d, double& s0, double& s1, int& f0, int& f1) const {
    s0 = -std::numeric_limits<double>::infinity();
    s1 = std::numeric_limits<double>::infinity();
    f0 = f1 = 0;
    for (int i = 0; i < 3; ++i) {
      if (d[i] == 0) {
        if (o[i] < lo_[i] || o[i] > hi_[i]) return false;
        continue;
      }
      double inv = 1 / d[i];
      double ta = (lo_[i] - o[i]) * inv, tb = (hi_[i] - o[i]) * inv;
      int fa = faceCode(i, 0), fb = faceCode(i, 1);
      if (ta > tb) std::swap(ta, tb), std::swap(fa, fb);
      if (ta > s0) s0 = ta, f0 = fa;
      if (tb < s1) s1 = tb, f1 = fb;
    }
    return s0 <= s1;
  }

  // Moves p (near the quadric) onto it along the gradient: Newton's step on F in the
  // normal direction, p <- p - F grad F / |grad F|^2, kept only while it reduces |F|.
  Vec3d project(Vec3d p) const {
    double f = form_.eval(p);
    for (int it = 0; it < 3 && f != 0; ++it) {
      Vec3d g = form_.gradient(p);
      double g2 = dot(g, g);
      if (!(g2 > 0)) break;
      Vec3d q = p - g * (f / g2);
      double fq = form_.eval(q);
      if (!(std::abs(fq) < std::abs(f))) break;
      p = q, f = fq;
    }
    return p;
  }

  // A bound on the distance from p to the quadric, from its residual. With r the
  // residual |F(p)| plus its rounding and g = |grad F(p)|, F along the normal is
  // r - g s + q s^2 with |q| <= lambda; if 4 lambda r < g^2 it changes sign before
  // s = 2r/g, so a surface point lies within 2r/g (rigorous). Near a singular point
  // (the cone's apex, g -> 0) the fallback 2 sqrt(r / lambda) is the exact bound for the
  // canonical cone and a heuristic for other singular quadrics.
  double distanceBound(const Vec3d& p) const {
    constexpr double eps = std::numeric_limits<double>::epsilon();
    double r = std::abs(form_.eval(p)) + 16 * eps * form_.evalAbs(p);
    double g = length(form_.gradient(p));
    double lambda = lambda_;
    if (4 * lambda * r < g * g) return 2 * r / g;
    return lambda > 0 ? 2 * std::sqrt(r / lambda) : 2 * r / std::max(g, 1e-300);
  }

 private:
  QuadricForm form_;
  Vec3d lo_, hi_, center_;
  double lambda_ = 0;
  bool clipped_ = false, capped_ = false;
};

}  // namespace lancer::quadrics
