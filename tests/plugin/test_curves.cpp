// "test_curves": Embree's native curves from inline control points. A test-only shape
// (not part of the scene contract): it exercises EmbreeScene::addCurves and the curve
// maths of core/geometry/curves.h, on which the future "hair" plugin builds.
//
//   {"type": "test_curves", "basis": "bezier", "curve": "round",
//    "points": [-1, 0, 0,  -0.3, 0.5, 0,  0.3, -0.5, 0,  1, 0, 0], "radius": 0.05}
//
// Keys:
//   basis    "linear" (default), "bezier", "bspline" or "catmull_rom": how the points make
//            the centre line (formulas in core/geometry/curves.h).
//   curve    "round" (default, a tube), "flat" (a ribbon facing the ray) or
//            "normal_oriented" (a ribbon facing `normals`; cubic bases only).
//   points   a flat list of x, y, z control points.
//   radius   one number >= 0 (default 0.05), or `radii`: one per point, each >= 0. A zero
//            radius is a strand's tapered tip (hair ends in one), or a strand of no width
//            at all, which Embree never hits and which emits nothing: the torture suite
//            (tests/torture/zero_radius_curves.json) renders both.
//   normals  normal_oriented only (required there): one x, y, z per point.
//   strands  optional list of point counts, one per strand, summing to the number of
//            points (default: one strand of every point). A strand of n points has n - 1
//            linear segments, (n - 1) / 3 bezier segments (n = 3k + 1), n - 3 bspline
//            segments, and for catmull_rom n - 1 segments: the shape duplicates the first
//            and last point of each strand so that the curve passes through all n
//            (Catmull-Rom reaches only the middle two points of a segment).
//   transform the usual list; rotations, uniform scales and translations only (radii
//            scale with it).
//
// The hit (core/geometry/curves.h): uv = (u in the segment, h across the curve in
// [-1, 1]), dpdu the tangent, primId the segment (counted over all strands). area() sums
// 2 pi r |c'| du (round) or 2 r |c'| du (ribbons) per segment; sampleArea is the core's
// CurveAreaSampler (uniform up to its table of 16 steps per segment). Like hair, it
// requests the effect "deep_shadows" (lights with shadow_method deep_shadows then build
// their maps).
#include <algorithm>
#include <cmath>

#include "core/effects/effects.h"
#include "core/error.h"
#include "core/geometry/curves.h"
#include "core/geometry/shape.h"
#include "core/math/float_error.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"

LANCER_PLUGIN()

namespace lancer {
namespace {

class TestCurves final : public Shape {
 public:
  TestCurves(CurveBasis basis, CurveType type, std::vector<CurveVertex> points, std::vector<Vec3f> normals,
             std::vector<uint32_t> segments, const Transform& toWorld)
      : basis_(basis),
        type_(type),
        points_(std::move(points)),
        normals_(std::move(normals)),
        segments_(std::move(segments)),
        toObject_(toWorld.inverse()),
        identity_(toWorld.isIdentity()),
        sampler_(basis_, type_, points_, segments_, &normals_) {}

  uint32_t attach(EmbreeScene& scene, uint32_t mask) override {
    return scene.addCurves(basis_, type_, points_, segments_,
                           type_ == CurveType::NormalOriented ? &normals_ : nullptr, mask);
  }

  SurfaceHit surfaceHit(const Ray& ray, const RayHit& hit) const override {
    SurfaceHit s = curveSurfaceHit(basis_, type_, &points_[segments_[hit.primId]], ray, hit);
    if (!identity_) s.objectP = toObject_.point(s.p);
    return s;
  }

  float area() const override { return float(sampler_.area()); }

  SurfaceSample sampleArea(Vec2f u, float uPick) const override { return sampler_.sample(u, uPick); }

  // Strands ask for deep shadows (Lokovic and Veach): a light with shadow_method
  // deep_shadows builds its map only for a scene that holds some (plugins/hair).
  void declareEffects(EffectsBuilder& b, const std::string& label) const override {
    b.request("deep_shadows", "strands in", label);
  }

  std::string describe() const override {
    size_t n = segments_.size();
    return "curves: " + std::to_string(n) + " " + curveTypeName(type_) + " " + curveBasisName(basis_) +
           (n == 1 ? " segment" : " segments");
  }

 private:
  CurveBasis basis_;
  CurveType type_;
  std::vector<CurveVertex> points_;
  std::vector<Vec3f> normals_;
  std::vector<uint32_t> segments_;
  Transform toObject_;
  bool identity_;
  CurveAreaSampler sampler_;
};

std::vector<Vec3f> readTriples(const Params& params, const std::string& key) {
  std::vector<double> v = params.numbers(key);
  if (v.empty() || v.size() % 3 != 0) params.fail(key, "expected a non-empty flat list of x, y, z triples");
  std::vector<Vec3f> out(v.size() / 3);
  for (size_t i = 0; i < out.size(); ++i)
    out[i] = Vec3f(float(v[3 * i]), float(v[3 * i + 1]), float(v[3 * i + 2]));
  return out;
}

std::unique_ptr<Shape> makeTestCurves(const Params& params, BuildContext&) {
  CurveBasis basis = readCurveBasis(params, "basis", "linear");
  CurveType type = readCurveType(params, "curve", "round");
  if (type == CurveType::NormalOriented && basis == CurveBasis::Linear)
    params.fail("curve", "normal_oriented curves need a cubic basis (bezier, bspline or catmull_rom)");

  std::vector<Vec3f> positions = readTriples(params, "points");
  std::vector<float> radii(positions.size(), 0.05f);
  if (params.has("radii")) {
    if (params.has("radius")) params.fail("radii", "give either 'radius' or 'radii', not both");
    std::vector<double> r = params.numbers("radii");
    if (r.size() != positions.size())
      params.fail("radii", "expected " + std::to_string(positions.size()) + " radii (one per point), got " +
                               std::to_string(r.size()));
    for (size_t i = 0; i < r.size(); ++i) {
      if (!(r[i] >= 0)) params.fail("radii", "expected radii >= 0");
      radii[i] = float(r[i]);
    }
  } else {
    std::fill(radii.begin(), radii.end(), float(params.nonNegative("radius", 0.05)));
  }
  std::vector<Vec3f> normals;
  if (type == CurveType::NormalOriented) {
    if (!params.has("normals"))
      params.fail("normals", "normal_oriented curves need 'normals' (one per point)");
    normals = readTriples(params, "normals");
    if (normals.size() != positions.size())
      params.fail("normals", "expected " + std::to_string(positions.size()) +
                                 " normals (one per point), got " + std::to_string(normals.size()));
  } else if (params.has("normals")) {
    params.fail("normals", "only normal_oriented curves take normals");
  }

  std::vector<uint32_t> counts;
  if (params.has("strands")) {
    size_t sum = 0;
    for (double c : params.numbers("strands")) {
      if (!(c >= 1) || c != std::floor(c)) params.fail("strands", "expected positive integer point counts");
      counts.push_back(uint32_t(c));
      sum += size_t(c);
    }
    if (sum != positions.size())
      params.fail("strands", "the strands hold " + std::to_string(sum) + " points; 'points' has " +
                                 std::to_string(positions.size()));
  } else {
    counts.push_back(uint32_t(positions.size()));
  }

  Transform toWorld = readTransform(params, "transform");
  double scale = 1;
  if (!toWorld.isSimilarity(&scale))
    params.fail("transform", "curves take only rotations, uniform scales and translations");

  std::vector<CurveVertex> points;
  std::vector<Vec3f> outNormals;
  std::vector<uint32_t> segments;
  uint32_t first = 0;
  for (size_t s = 0; s < counts.size(); ++s) {
    std::vector<CurveVertex> strand;
    std::vector<Vec3f> strandNormals;
    for (uint32_t i = first; i < first + counts[s]; ++i) {
      strand.push_back({toWorld.point(positions[i]), float(radii[i] * scale)});
      if (!normals.empty()) strandNormals.push_back(normalize(toWorld.normal(normals[i])));
    }
    if (basis == CurveBasis::CatmullRom) {  // through every point: duplicate the ends
      strand = catmullRomWithEnds(strand);
      strandNormals = catmullRomWithEnds(strandNormals);
    }
    if (!strandSegments(basis, uint32_t(points.size()), uint32_t(strand.size()), segments)) {
      std::string need = basis == CurveBasis::Linear    ? "at least 2 points"
                         : basis == CurveBasis::Bezier  ? "3k + 1 points (k >= 1)"
                         : basis == CurveBasis::BSpline ? "at least 4 points"
                                                        : "at least 2 points";
      params.fail(params.has("strands") ? "strands" : "points",
                  "strand " + std::to_string(s) + " has " + std::to_string(counts[s]) + " points; a " +
                      std::string(curveBasisName(basis)) + " strand needs " + need);
    }
    points.insert(points.end(), strand.begin(), strand.end());
    outNormals.insert(outNormals.end(), strandNormals.begin(), strandNormals.end());
    first += counts[s];
  }
  return std::make_unique<TestCurves>(basis, type, std::move(points), std::move(outNormals),
                                      std::move(segments), toWorld);
}

}  // namespace

LANCER_REGISTER_TYPE(Shape, "test_curves", makeTestCurves);

}  // namespace lancer
