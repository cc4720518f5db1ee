// Strands (polylines with a radius per point) as the control points and segments of
// Embree curves of a basis (core/geometry/curves.h), the way the shape "hair" builds them
// and its benchmark measures them. A strand of n points gives, for
//   catmull_rom  n + 2 points: the first and last duplicated (the curve passes through all);
//   bspline      n + 2 points: phantom ends 2 P0 - P1 and 2 P(n-1) - P(n-2), so that the
//                uniform B-spline starts exactly at P0, (P-1 + 4 P0 + P1) / 6 = P0;
//   bezier       3 (n - 1) + 1 points: each Catmull-Rom segment converted exactly,
//                B1 = P(i) + (P(i+1) - P(i-1)) / 6, B2 = P(i+1) - (P(i+2) - P(i)) / 6;
//   linear       the n points;
// and n - 1 segments in every basis, so that segment k of a strand lies between its source
// points k and k + 1 (segmentPoint). Radii are interpolated like the points (and kept >= 0).
#pragma once
#include <cstdint>
#include <vector>

#include "core/geometry/curves.h"

namespace lancer::hair {

struct StrandCurves {
  std::vector<CurveVertex> points;    // the control points
  std::vector<uint32_t> segments;     // each segment's first control point
  std::vector<uint32_t> segmentPoint; // each segment's first point in the source polylines
};

// The control points the strands of `counts` points need in `basis` (for memory budgets).
uint64_t strandControlPoints(CurveBasis basis, const std::vector<uint32_t>& counts);

// polyline: the strands' points, counts[s] consecutive ones per strand (each >= 2).
StrandCurves strandCurves(CurveBasis basis, const std::vector<uint32_t>& counts,
                          const std::vector<CurveVertex>& polyline);

}  // namespace lancer::hair
