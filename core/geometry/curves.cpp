#include "core/geometry/curves.h"

#include <algorithm>
#include <cmath>

#include "core/math/float_error.h"
#include "core/params/params.h"

namespace lancer {

const char* curveBasisName(CurveBasis basis) {
  switch (basis) {
    case CurveBasis::Linear:
      return "linear";
    case CurveBasis::Bezier:
      return "bezier";
    case CurveBasis::BSpline:
      return "bspline";
    case CurveBasis::CatmullRom:
      return "catmull_rom";
  }
  return "?";
}

const char* curveTypeName(CurveType type) {
  switch (type) {
    case CurveType::Round:
      return "round";
    case CurveType::Flat:
      return "flat";
    case CurveType::NormalOriented:
      return "normal_oriented";
  }
  return "?";
}

namespace {

// The basis weights w[i] and their derivatives dw[i] at u.
void basisWeights(CurveBasis basis, double u, double w[4], double dw[4]) {
  double s = 1 - u;
  switch (basis) {
    case CurveBasis::Linear:
      w[0] = s, w[1] = u, w[2] = w[3] = 0;
      dw[0] = -1, dw[1] = 1, dw[2] = dw[3] = 0;
      return;
    case CurveBasis::Bezier:
      w[0] = s * s * s, w[1] = 3 * u * s * s, w[2] = 3 * u * u * s, w[3] = u * u * u;
      dw[0] = -3 * s * s, dw[1] = 3 * s * (1 - 3 * u), dw[2] = 3 * u * (2 - 3 * u), dw[3] = 3 * u * u;
      return;
    case CurveBasis::BSpline:
      w[0] = s * s * s / 6, w[1] = (3 * u * u * u - 6 * u * u + 4) / 6;
      w[2] = (-3 * u * u * u + 3 * u * u + 3 * u + 1) / 6, w[3] = u * u * u / 6;
      dw[0] = -s * s / 2, dw[1] = (3 * u * u - 4 * u) / 2, dw[2] = (-3 * u * u + 2 * u + 1) / 2,
      dw[3] = u * u / 2;
      return;
    case CurveBasis::CatmullRom:
      w[0] = (-u * u * u + 2 * u * u - u) / 2, w[1] = (3 * u * u * u - 5 * u * u + 2) / 2;
      w[2] = (-3 * u * u * u + 4 * u * u + u) / 2, w[3] = (u * u * u - u * u) / 2;
      dw[0] = (-3 * u * u + 4 * u - 1) / 2, dw[1] = (9 * u * u - 10 * u) / 2;
      dw[2] = (-9 * u * u + 8 * u + 1) / 2, dw[3] = (3 * u * u - 2 * u) / 2;
      return;
  }
}

}  // namespace

CurvePoint evaluateCurve(CurveBasis basis, const CurveVertex* points, double u) {
  double w[4], dw[4];
  basisWeights(basis, u, w, dw);
  CurvePoint c;
  for (uint32_t i = 0; i < curveSpan(basis); ++i) {
    Vec3d p(points[i].p);
    c.p += p * w[i];
    c.dpdu += p * dw[i];
    c.radius += double(points[i].radius) * w[i];
    c.dradius += double(points[i].radius) * dw[i];
  }
  return c;
}

bool strandSegments(CurveBasis basis, uint32_t first, uint32_t count, std::vector<uint32_t>& starts) {
  switch (basis) {
    case CurveBasis::Linear:
      if (count < 2) return false;
      for (uint32_t k = 0; k + 1 < count; ++k) starts.push_back(first + k);
      return true;
    case CurveBasis::Bezier:
      if (count < 4 || (count - 1) % 3 != 0) return false;
      for (uint32_t k = 0; k + 1 < count; k += 3) starts.push_back(first + k);
      return true;
    case CurveBasis::BSpline:
    case CurveBasis::CatmullRom:
      if (count < 4) return false;
      for (uint32_t k = 0; k + 3 < count; ++k) starts.push_back(first + k);
      return true;
  }
  return false;
}

std::vector<CurveVertex> catmullRomWithEnds(const std::vector<CurveVertex>& points) {
  std::vector<CurveVertex> out;
  if (points.empty()) return out;
  out.reserve(points.size() + 2);
  out.push_back(points.front());
  out.insert(out.end(), points.begin(), points.end());
  out.push_back(points.back());
  return out;
}

std::vector<Vec3f> catmullRomWithEnds(const std::vector<Vec3f>& normals) {
  std::vector<Vec3f> out;
  if (normals.empty()) return out;
  out.reserve(normals.size() + 2);
  out.push_back(normals.front());
  out.insert(out.end(), normals.begin(), normals.end());
  out.push_back(normals.back());
  return out;
}

double acrossCurveOffset(const CurvePoint& c, const Vec3d& p, const Vec3d& d, Vec3d* across) {
  Vec3d b = cross(d, c.dpdu);
  double len = length(b);
  if (!(len > 0) || !std::isfinite(len) || !(c.radius > 0)) {
    if (across) *across = Vec3d(0.0);
    return 0;
  }
  b = b / len;
  if (across) *across = b;
  return std::clamp(dot(p - c.p, b) / c.radius, -1.0, 1.0);
}

SurfaceHit curveSurfaceHit(CurveBasis basis, CurveType type, const CurveVertex* points, const Ray& ray,
                           const RayHit& hit) {
  CurvePoint c = evaluateCurve(basis, points, double(hit.u));
  Vec3d o(ray.origin), d(ray.direction);
  Vec3d p = o + d * double(hit.t);
  double tangentLength = length(c.dpdu);
  Vec3d tangent = tangentLength > 0 ? c.dpdu / tangentLength : Vec3d(0.0);
  Vec3d embreeNormal(hit.ng);
  double embreeLength = length(embreeNormal);

  SurfaceHit s;
  Vec3d ng, across;
  double h = 0;
  if (type == CurveType::NormalOriented) {
    ng = embreeLength > 0 && std::isfinite(embreeLength) ? embreeNormal / embreeLength : -normalize(d);
    across = cross(ng, tangent);
    double len = length(across);
    across = len > 0 ? across / len : Vec3d(0.0);
    h = std::clamp(2.0 * double(hit.v) - 1.0, -1.0, 1.0);
  } else {
    h = acrossCurveOffset(c, p, d, &across);
    if (type == CurveType::Flat) {
      ng = -(d - tangent * dot(d, tangent));
    } else {
      ng = embreeNormal;
      // Embree's normal is the tube's, away from the centre line; should it be missing,
      // the offset from the centre line without its component along the tangent.
      Vec3d radial = p - c.p;
      if (!(embreeLength > 0) || !std::isfinite(embreeLength)) ng = radial - tangent * dot(radial, tangent);
      if (dot(ng, radial) < 0) ng = -ng;
    }
    double len = length(ng);
    ng = len > 0 && std::isfinite(len) ? ng / len : -normalize(d);
  }

  s.p = Vec3f(p);
  // o + t d in float (Embree's own arithmetic) is within gamma(3) of |o| + |t d|.
  Vec3f pAbs = abs(ray.origin) + abs(ray.direction * hit.t);
  s.pError = pAbs * gamma(3) + Vec3f(float(kCurveHitError * std::max(c.radius, 0.0)));
  s.ng = Vec3f(ng);
  s.ns = s.ng;
  s.uv = {hit.u, float(h)};
  s.objectP = s.p;
  s.dpdu = Vec3f(c.dpdu);
  s.dpdv = Vec3f(across * c.radius);
  s.primId = hit.primId;
  s.barycentric = {hit.u, hit.v};
  return s;
}

double curveSegmentArea(CurveBasis basis, CurveType type, const CurveVertex* points) {
  // 8-point Gauss-Legendre nodes and weights on [-1, 1].
  static const double x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
  static const double w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  double sum = 0;
  for (int i = 0; i < 4; ++i)
    for (double sign : {-1.0, 1.0}) {
      CurvePoint c = evaluateCurve(basis, points, 0.5 + 0.5 * sign * x[i]);
      sum += w[i] * 0.5 * std::max(c.radius, 0.0) * length(c.dpdu);
    }
  return (type == CurveType::Round ? 2 * M_PI : 2.0) * sum;
}

}  // namespace lancer

namespace lancer {

CurveAreaSampler::CurveAreaSampler(CurveBasis basis, CurveType type, const std::vector<CurveVertex>& points,
                                   const std::vector<uint32_t>& segments, const std::vector<Vec3f>* normals)
    : basis_(basis), type_(type), points_(points), segments_(segments), normals_(normals) {
  areaCdf_.reserve(segments_.size());
  steps_.reserve(segments_.size() * (kSteps + 1));
  for (uint32_t start : segments_) {
    totalArea_ += curveSegmentArea(basis_, type_, &points_[start]);
    areaCdf_.push_back(totalArea_);
    double sum = 0;
    steps_.push_back(0);
    CurvePoint prev = evaluateCurve(basis_, &points_[start], 0);
    for (int k = 1; k <= kSteps; ++k) {
      CurvePoint c = evaluateCurve(basis_, &points_[start], double(k) / kSteps);
      sum += 0.5 * (prev.radius * length(prev.dpdu) + c.radius * length(c.dpdu)) / kSteps;
      steps_.push_back(float(sum));
      prev = c;
    }
  }
}

SurfaceSample CurveAreaSampler::sample(Vec2f u, float uPick) const {
  SurfaceSample s;
  if (segments_.empty()) return s;
  double target = double(uPick) * totalArea_;
  size_t k = std::min<size_t>(std::upper_bound(areaCdf_.begin(), areaCdf_.end(), target) - areaCdf_.begin(),
                              segments_.size() - 1);
  // u along the segment by the table (linear between its steps).
  const float* table = &steps_[k * (kSteps + 1)];
  float goal = u.x * table[kSteps];
  int step = int(std::upper_bound(table, table + kSteps + 1, goal) - table) - 1;
  step = std::clamp(step, 0, kSteps - 1);
  float width = table[step + 1] - table[step];
  double along = (step + (width > 0 ? (goal - table[step]) / width : 0.5f)) / kSteps;
  const CurveVertex* cp = &points_[segments_[k]];
  CurvePoint c = evaluateCurve(basis_, cp, along);
  Vec3d t = normalize(c.dpdu), a, b;
  Vec3f tf(t), af, bf;
  orthonormalBasis(tf, af, bf);
  a = Vec3d(af), b = Vec3d(bf);
  Vec3d p, n;
  if (type_ == CurveType::Round) {
    double phi = 2 * M_PI * u.y;
    n = a * std::cos(phi) + b * std::sin(phi);
    p = c.p + n * c.radius;
  } else {
    if (type_ == CurveType::NormalOriented && normals_) {
      // The ribbon turned by the normal of the segment's nearest control point.
      uint32_t nearest = uint32_t(std::lround(along * (curveSpan(basis_) - 1)));
      Vec3d across = cross(Vec3d((*normals_)[segments_[k] + nearest]), t);
      if (length(across) > 0) {
        a = normalize(across);
        b = cross(t, a);
      }
    }
    n = b;
    p = c.p + a * ((2.0 * u.y - 1.0) * c.radius);
  }
  s.p = Vec3f(p);
  s.n = Vec3f(normalize(n));
  s.pError = abs(s.p) * gamma(4) + Vec3f(float(kCurveHitError * c.radius));
  return s;
}

CurveBasis readCurveBasis(const Params& params, const std::string& key, const std::string& fallback) {
  std::string name = params.choice(key, {"linear", "bezier", "bspline", "catmull_rom"}, fallback);
  return name == "linear"    ? CurveBasis::Linear
         : name == "bezier"  ? CurveBasis::Bezier
         : name == "bspline" ? CurveBasis::BSpline
                             : CurveBasis::CatmullRom;
}

CurveType readCurveType(const Params& params, const std::string& key, const std::string& fallback) {
  std::string name = params.choice(key, {"round", "flat", "normal_oriented"}, fallback);
  return name == "round" ? CurveType::Round : name == "flat" ? CurveType::Flat : CurveType::NormalOriented;
}

}  // namespace lancer
