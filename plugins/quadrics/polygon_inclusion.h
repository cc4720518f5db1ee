// Point-in-polygon tests of the seed's 3.1.2.3, used by the "polygon" shape (3.4.2.4:
// ray-plane intersection, then inclusion in the plane). Header-only so that the tests and
// benchmarks/polygon can call them directly. Both work on the polygon projected to 2D and
// agree on every point of a simple polygon except on its boundary, where each makes its
// own deterministic choice:
//
// - crossing number ("Test sur le nombre de points d'intersection"): count the crossings
//   of the half-line from p towards +x with the edges; odd is inside. The seed asks for a
//   half-line that passes through no vertex; the half-open rule does the same without
//   choosing a line: an edge counts only when exactly one endpoint lies strictly above p
//   (a.y > p.y), as if the half-line were moved up by an infinitesimal. A vertex is then
//   crossed once or not at all, never twice. Each edge is evaluated with its endpoints in a
//   canonical order (lower y first), so two polygons sharing an edge compute the same
//   numbers for it and a point of that edge lies in exactly one of them (watertight).
//   Cost: one multiply-subtract pair per straddling edge, no division, no transcendental.
// - angle sum ("Test sur les angles"): the sum of the signed angles subtended at p by the
//   edges is +-2 pi inside and 0 outside; inside when |sum| > pi. One atan2 per edge, so it
//   costs several times more (benchmarks/polygon). On an edge the angle is pi exactly in
//   exact arithmetic, so the boundary is decided by rounding: deterministic, not watertight.
#pragma once
#include <cmath>
#include <cstddef>

#include "core/math/vec.h"

namespace lancer::polygon {

using Point2 = Vec2<double>;

inline bool insideCrossing(const Point2* v, size_t n, const Point2& p) {
  bool inside = false;
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Point2 &a = v[j], &b = v[i];
    if ((a.y > p.y) == (b.y > p.y)) continue;  // the edge does not straddle the half-line
    const Point2& lo = a.y < b.y ? a : b;
    const Point2& hi = a.y < b.y ? b : a;
    // The crossing's x exceeds p.x  <=>  (p.y - lo.y)(hi.x - lo.x) > (p.x - lo.x)(hi.y - lo.y).
    double s = (p.y - lo.y) * (hi.x - lo.x) - (p.x - lo.x) * (hi.y - lo.y);
    if (s > 0) inside = !inside;
  }
  return inside;
}

inline bool insideAngleSum(const Point2* v, size_t n, const Point2& p) {
  double sum = 0;
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    double ax = v[j].x - p.x, ay = v[j].y - p.y, bx = v[i].x - p.x, by = v[i].y - p.y;
    sum += std::atan2(ax * by - ay * bx, ax * bx + ay * by);  // the signed angle from a to b
  }
  return std::abs(sum) > M_PI;
}

// Distance from p to the polygon's boundary (tests use it to exclude near-boundary points).
inline double boundaryDistance(const Point2* v, size_t n, const Point2& p) {
  double best = INFINITY;
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    double ex = v[i].x - v[j].x, ey = v[i].y - v[j].y, px = p.x - v[j].x, py = p.y - v[j].y;
    double l2 = ex * ex + ey * ey;
    double s = l2 > 0 ? std::fmax(0.0, std::fmin(1.0, (px * ex + py * ey) / l2)) : 0;
    best = std::fmin(best, std::hypot(px - s * ex, py - s * ey));
  }
  return best;
}

}  // namespace lancer::polygon
