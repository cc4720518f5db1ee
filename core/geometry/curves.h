// Curves: the maths of Embree's native curve geometry (EmbreeScene::addCurves), shared by
// the shapes that build curves (the test plugin's "test_curves", later "hair").
//
// A curve is a list of segments; each reads 2 (linear) or 4 (cubic) consecutive control
// points from its start index, each point carrying a radius. The centre line c(u) and the
// radius r(u) of a segment, u in [0, 1], use the same basis:
//   linear       c = (1-u) P0 + u P1
//   bezier       c = (1-u)^3 P0 + 3u(1-u)^2 P1 + 3u^2(1-u) P2 + u^3 P3   (through P0 and P3)
//   bspline      c = [(1-u)^3 P0 + (3u^3 - 6u^2 + 4) P1 + (-3u^3 + 3u^2 + 3u + 1) P2 + u^3 P3] / 6
//   catmull_rom  c = [(-u^3 + 2u^2 - u) P0 + (3u^3 - 5u^2 + 2) P1 + (-3u^3 + 4u^2 + u) P2
//                     + (u^3 - u^2) P3] / 2                                   (through P1 and P2)
// (Embree's bases; evaluateCurve agrees with rtcInterpolate1 on Embree's own buffers, see
// tests/cpp/test_curves.cpp). Consecutive segments of a strand overlap by 3 points for
// bspline and catmull_rom and share one for linear and bezier (strandSegments).
//
// Catmull-Rom reaches only the middle two of its four points, so a strand through all of
// its points needs the first and the last duplicated. That is the job of the shape that
// builds the curve (catmullRomWithEnds), not of the wrapper, which passes to Embree what
// it is given.
//
// The hit (curveSurfaceHit), in the space of the ray given (a prototype's for instances):
//   p      = o + t d, Embree's t
//   dpdu   = c'(u), the tangent along the segment
//   uv     = (u, h), u Embree's parameter in the segment (RayHit::primId is the segment)
//   h      the across-curve offset in [-1, 1]. Round curves (Embree reports v = 0) and flat
//          linear curves (v = 0 too): h = ((p - c(u)) . b) / r(u), b = (d x c'(u)) / |d x c'(u)|,
//          the signed distance of the hit from the centre line, across the ray and the
//          curve, over the radius. For a straight tube of radius r and a ray passing at
//          distance s from its axis (signed along b) this is exactly s / r; 0 through the
//          axis, +-1 at the silhouettes. Flat cubic curves: Embree's v, which is the same
//          quantity. Normal-oriented curves: h = 2v - 1 (v in [0, 1] across the ribbon),
//          the offset along b = (n x c') / |n x c'|, n the ribbon's normal.
//   ng     round: Embree's normal, normalised and turned away from the centre line;
//          flat: facing the ray, -(d - T (d.T)) / |...| with T the unit tangent;
//          normal-oriented: Embree's normal (the interpolated control-point normals).
//   ns     = ng; dpdv = b r(u) (p moves by dpdv per unit of h); dndu = dndv = 0.
//   pError the rounding of o + t d, plus kCurveHitError r(u) for Embree's curve solver.
#pragma once
#include <vector>

#include "core/geometry/embree_scene.h"
#include "core/geometry/shape.h"

namespace lancer {

// The bound on the error of Embree's curve hit points, relative to the radius at the
// hit (its curve solvers work in float, and the cubic ones iterate to a tolerance; measured
// on straight tubes, Curves.StraightRoundCurvesAreCylinders: up to 2.5e-5 of the radius).
constexpr float kCurveHitError = 1e-4f;

struct CurvePoint {
  Vec3d p;  // the centre line
  double radius = 0;
  Vec3d dpdu;          // dc/du
  double dradius = 0;  // dr/du
};

// The number of control points a segment reads: 2 (linear) or 4.
inline uint32_t curveSpan(CurveBasis basis) {
  return basis == CurveBasis::Linear ? 2 : 4;
}
const char* curveBasisName(CurveBasis basis);  // "linear", "bezier", "bspline", "catmull_rom"
const char* curveTypeName(CurveType type);     // "round", "flat", "normal_oriented"

// c(u), r(u) and their derivatives on the segment whose first control point is `points`.
CurvePoint evaluateCurve(CurveBasis basis, const CurveVertex* points, double u);

// The start indices of the segments of one strand of `count` control points beginning at
// `first`, appended to `starts`: linear count-1 segments, bezier (count-1)/3 (count must
// be 3k+1), bspline and catmull_rom count-3. False when count is too small or, for
// bezier, not 3k+1.
bool strandSegments(CurveBasis basis, uint32_t first, uint32_t count, std::vector<uint32_t>& starts);

// The control points of a Catmull-Rom strand through every one of `points`: the first and
// the last duplicated (count + 2 points, count - 1 segments).
std::vector<CurveVertex> catmullRomWithEnds(const std::vector<CurveVertex>& points);
std::vector<Vec3f> catmullRomWithEnds(const std::vector<Vec3f>& normals);

// h for a point p on a round or flat curve at c, hit by a ray of direction d (see above);
// `across` (if given) gets the unit b. 0 when d is parallel to the tangent.
double acrossCurveOffset(const CurvePoint& c, const Vec3d& p, const Vec3d& d, Vec3d* across = nullptr);

// The SurfaceHit of an Embree hit on a curve segment whose first control point is
// `points` (see above). objectP is set to p: shapes that transform their control points
// replace it with the point in their own space.
SurfaceHit curveSurfaceHit(CurveBasis basis, CurveType type, const CurveVertex* points, const Ray& ray,
                           const RayHit& hit);

// The area of the surface over the segment: 2 pi r |c'| du integrated (round) or 2 r |c'| du
// (flat and normal-oriented ribbons, one side), by 8-point Gauss-Legendre quadrature.
double curveSegmentArea(CurveBasis basis, CurveType type, const CurveVertex* points);

// Points on a set of curve segments, uniform by area (an emitting strand, Shape::sampleArea):
// a segment in proportion to its area, then u along it from a piecewise-linear table of
// the integral of r |c'| at kSteps + 1 values of u (uniform up to that table), then the
// angle around a tube or the offset across a ribbon. The points, segments and normals
// stay the caller's: they must outlive the sampler.
class CurveAreaSampler {
 public:
  static constexpr int kSteps = 16;
  CurveAreaSampler(CurveBasis basis, CurveType type, const std::vector<CurveVertex>& points,
                   const std::vector<uint32_t>& segments, const std::vector<Vec3f>* normals);
  double area() const { return totalArea_; }
  SurfaceSample sample(Vec2f u, float uPick) const;

 private:
  CurveBasis basis_;
  CurveType type_;
  const std::vector<CurveVertex>& points_;
  const std::vector<uint32_t>& segments_;
  const std::vector<Vec3f>* normals_;
  double totalArea_ = 0;
  std::vector<double> areaCdf_;
  std::vector<float> steps_;
};

// The keys "basis" and "curve" of a curve shape (names as curveBasisName, curveTypeName).
class Params;
CurveBasis readCurveBasis(const Params& params, const std::string& key, const std::string& fallback);
CurveType readCurveType(const Params& params, const std::string& key, const std::string& fallback);

}  // namespace lancer
