#include "plugins/hair/strand_curves.h"

#include <algorithm>

namespace lancer::hair {

namespace {

// wa a + wb b, points and radii alike: a control point when the weights sum to 1, a
// difference (a tangent) when they sum to 0, whose radius may be negative.
CurveVertex combine(const CurveVertex& a, float wa, const CurveVertex& b, float wb) {
  CurveVertex v;
  v.p = a.p * wa + b.p * wb;
  v.radius = a.radius * wa + b.radius * wb;
  return v;
}

// A control point's radius stays >= 0 (a phantom end beyond a tip of radius 0 would be
// negative, which Embree does not take).
CurveVertex nonNegative(CurveVertex v) {
  v.radius = std::max(0.0f, v.radius);
  return v;
}

}  // namespace

uint64_t strandControlPoints(CurveBasis basis, const std::vector<uint32_t>& counts) {
  uint64_t total = 0;
  for (uint32_t n : counts)
    total += basis == CurveBasis::Linear ? n : basis == CurveBasis::Bezier ? 3ull * (n - 1) + 1 : n + 2ull;
  return total;
}

StrandCurves strandCurves(CurveBasis basis, const std::vector<uint32_t>& counts,
                          const std::vector<CurveVertex>& polyline) {
  StrandCurves c;
  c.points.reserve(strandControlPoints(basis, counts));
  c.segments.reserve(polyline.size());
  c.segmentPoint.reserve(polyline.size());
  size_t first = 0;
  for (uint32_t n : counts) {
    const uint32_t start = uint32_t(c.points.size());
    // P(i), clamped to the strand: P(-1) = P(0), P(n) = P(n - 1).
    auto P = [&](int64_t i) -> const CurveVertex& {
      return polyline[first + size_t(std::clamp<int64_t>(i, 0, int64_t(n) - 1))];
    };
    if (basis == CurveBasis::Linear) {
      for (uint32_t i = 0; i < n; ++i) c.points.push_back(P(i));
    } else if (basis == CurveBasis::CatmullRom) {
      for (int64_t i = -1; i <= int64_t(n); ++i) c.points.push_back(P(i));
    } else if (basis == CurveBasis::BSpline) {
      c.points.push_back(nonNegative(combine(P(0), 2, P(1), -1)));
      for (uint32_t i = 0; i < n; ++i) c.points.push_back(P(i));
      c.points.push_back(nonNegative(combine(P(n - 1), 2, P(int64_t(n) - 2), -1)));
    } else {
      c.points.push_back(P(0));
      for (int64_t i = 0; i + 1 < int64_t(n); ++i) {
        const CurveVertex &p0 = P(i), &p1 = P(i + 1);
        CurveVertex d0 = combine(p1, 1, P(i - 1), -1), d1 = combine(P(i + 2), 1, p0, -1);
        c.points.push_back(nonNegative(combine(p0, 1, d0, 1.0f / 6)));
        c.points.push_back(nonNegative(combine(p1, 1, d1, -1.0f / 6)));
        c.points.push_back(p1);
      }
    }
    const size_t before = c.segments.size();
    strandSegments(basis, start, uint32_t(c.points.size()) - start, c.segments);
    for (size_t k = before; k < c.segments.size(); ++k) c.segmentPoint.push_back(uint32_t(first + (k - before)));
    first += n;
  }
  return c;
}

}  // namespace lancer::hair
