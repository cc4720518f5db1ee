// "hair": strands as Embree's native curves.
//
//   {"type": "hair", "file": "data/head.hair", "basis": "catmull_rom", "curve": "round",
//    "root_radius": 0.004, "tip_radius": 0.001, "material": "hair",
//    "transform": [{"scale": 0.01}]}
//
//   {"type": "hair", "material": "fur", "root_radius": 0.01, "tip_radius": 0.002,
//    "groom": {"surface": {"type": "mesh", "file": "data/ball.obj"}, "style": "fur",
//              "density": 3000, "length": 0.25, "segments": 8, "seed": 7}}
//
// Keys:
//   file       strands from Cem Yuksel's `.hair` or lancer's `.strands` format
//              (plugins/hair/strand_files.h describes both), or
//   groom      strands grown on a triangle mesh (plugins/hair/groom.h has the maths):
//                surface     an object dict of a triangle-mesh shape (mesh, quad, box)
//                count | density   strands in all, or strands per unit area
//                density_texture   a texture name: its value (the largest channel) at the
//                            root's (u, v) over its maximum is the chance a root is kept
//                style       straight (default), wavy, curly, fur, beard, moustache: the
//                            defaults of the keys below
//                length, length_variation, triangle_variation, segments (16), direction
//                ([0,-1,0]), lean, deviation (degrees), droop, wave_amplitude,
//                wave_frequency, curl_radius, curl_turns, color, color_variation, seed
//   basis      how each strand's points make the curve: "catmull_rom" (default: through
//              every point; the first and last are duplicated), "bspline" (smoother, through
//              the two ends: phantom end points 2 P0 - P1), "bezier" (the Catmull-Rom curve
//              converted exactly to Bezier segments), "linear".
//   curve      "round" (default, tubes) or "flat" (ribbons that face the ray).
//   radius     one radius for every point, or root_radius and tip_radius: a taper along the
//              strand's length. Without them the file's thicknesses (halved: `.hair` gives
//              diameters) or its default thickness; a strand of no radius is an error.
//   radius_scale  multiplies the radii (files in other units), default 1.
//   transform  rotations, uniform scales and translations (radii scale with it).
//
// Attributes (texture "attribute"): "color", the strand's colour at the hit (from the file
// or the groom, interpolated along the strand; absent when neither gives one), and
// "transparency" (the `.hair` file's).
//
// The hit is core/geometry/curves.h's: uv = (u in the segment, h across the curve in
// [-1, 1]), dpdu the tangent, primId the segment. Thin strands: a strand narrower than a
// pixel is antialiased by the pixel samples (docs/hair.md has the measured cost).
#include <algorithm>
#include <cmath>

#include "core/effects/effects.h"
#include "core/error.h"
#include "core/geometry/curves.h"
#include "core/geometry/shape.h"
#include "core/params/params.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "plugins/hair/groom.h"
#include "plugins/hair/strand_curves.h"
#include "plugins/hair/strand_files.h"

namespace lancer {
namespace {

using hair::Strands;

class HairShape final : public Shape {
 public:
  HairShape(CurveBasis basis, CurveType type, std::vector<CurveVertex> points, std::vector<uint32_t> segments,
            std::vector<uint32_t> segmentPoint, Strands attributes, std::string description)
      : basis_(basis),
        type_(type),
        points_(std::move(points)),
        segments_(std::move(segments)),
        segmentPoint_(std::move(segmentPoint)),
        attributes_(std::move(attributes)),
        description_(std::move(description)),
        sampler_(basis_, type_, points_, segments_, nullptr) {}

  uint32_t attach(EmbreeScene& scene, uint32_t mask) override {
    return scene.addCurves(basis_, type_, points_, segments_, nullptr, mask);
  }

  SurfaceHit surfaceHit(const Ray& ray, const RayHit& hit) const override {
    return curveSurfaceHit(basis_, type_, &points_[segments_[hit.primId]], ray, hit);
  }

  float area() const override { return float(sampler_.area()); }
  SurfaceSample sampleArea(Vec2f u, float uPick) const override { return sampler_.sample(u, uPick); }
  std::string describe() const override { return description_; }
  // Lights with shadow_method deep_shadows build their maps only for scenes with strands.
  void declareEffects(EffectsBuilder& b, const std::string& label) const override {
    b.request("deep_shadows", "strands in", label);
  }

  // Per-point values interpolated between the segment's two points of the source polyline.
  bool attribute(const std::string& name, uint32_t primId, Vec2f uv, Color& value) const override {
    if (primId >= segmentPoint_.size()) return false;
    uint32_t a = segmentPoint_[primId];
    float u = std::clamp(uv.x, 0.0f, 1.0f);
    if (name == "color") {
      if (!attributes_.colors.empty()) {
        value = attributes_.colors[a] * (1 - u) + attributes_.colors[a + 1] * u;
        return true;
      }
      if (!attributes_.hasDefaultColor) return false;
      value = attributes_.defaultColor;
      return true;
    }
    if (name == "transparency") {
      float t = attributes_.transparency.empty()
                    ? attributes_.defaultTransparency
                    : attributes_.transparency[a] * (1 - u) + attributes_.transparency[a + 1] * u;
      value = Color(t);
      return true;
    }
    return false;
  }

 private:
  CurveBasis basis_;
  CurveType type_;
  std::vector<CurveVertex> points_;
  std::vector<uint32_t> segments_;
  std::vector<uint32_t> segmentPoint_;  // per segment: its first point in the source polyline
  Strands attributes_;                  // colours and transparency only (points cleared)
  std::string description_;
  CurveAreaSampler sampler_;
};

// The radius of every point: a taper, one radius, or the file's.
std::vector<float> strandRadii(const Params& params, const Strands& s) {
  double scale = params.positive("radius_scale", 1.0);
  std::vector<float> radii(s.points.size());
  if (params.has("root_radius") || params.has("tip_radius")) {
    if (params.has("radius")) params.fail("radius", "give either 'radius' or 'root_radius' and 'tip_radius'");
    double root = params.nonNegative("root_radius"), tip = params.nonNegative("tip_radius");
    size_t first = 0;
    for (uint32_t count : s.counts) {
      // The fraction of the strand's length at each point.
      double total = 0;
      for (uint32_t i = 1; i < count; ++i) total += length(s.points[first + i] - s.points[first + i - 1]);
      double along = 0;
      for (uint32_t i = 0; i < count; ++i) {
        if (i > 0) along += length(s.points[first + i] - s.points[first + i - 1]);
        double f = total > 0 ? along / total : double(i) / (count - 1);
        radii[first + i] = float(scale * (root + (tip - root) * f));
      }
      first += count;
    }
  } else if (params.has("radius")) {
    std::fill(radii.begin(), radii.end(), float(scale * params.nonNegative("radius")));
  } else if (!s.radii.empty()) {
    for (size_t i = 0; i < radii.size(); ++i) radii[i] = float(scale * s.radii[i]);
  } else if (s.defaultRadius > 0) {
    std::fill(radii.begin(), radii.end(), float(scale * s.defaultRadius));
  } else {
    params.fail("radius", "the strands have no thickness: give 'radius', or 'root_radius' and 'tip_radius'");
  }
  return radii;
}

std::unique_ptr<Shape> makeHair(const Params& params, BuildContext& context) {
  if (params.has("file") == params.has("groom"))
    params.fail("file", "give either 'file' (a .hair or .strands file) or 'groom'");
  Strands s;
  std::string source;
  if (params.has("file")) {
    s = *context.readAsset<Strands>(
        params, "file", "strands", "",
        [&](const std::filesystem::path& path) {
          return hair::loadStrandFile(path.string(), params.string("file"));
        },
        [](const Strands& h) { return vectorBytes(h.counts, h.points, h.radii, h.colors, h.transparency); });
    source = "'" + params.string("file") + "'";
  } else {
    s = hair::growGroom(params.object("groom"), context, &source);
  }
  CurveBasis basis = readCurveBasis(params, "basis", "catmull_rom");
  CurveType type = readCurveType(params, "curve", "round");
  if (type == CurveType::NormalOriented)
    params.fail("curve",
                "hair takes 'round' or 'flat' curves (normal_oriented needs normals, which strands lack)");
  Transform toWorld = readTransform(params, "transform");
  double scale = 1;
  if (!toWorld.isSimilarity(&scale))
    params.fail("transform", "hair takes only rotations, uniform scales and translations");
  std::vector<float> radii = strandRadii(params, s);

  // The polylines in world space, then their curves (strand_curves.h): Embree copies the
  // control points, hence twice their size in the budget.
  uint64_t controlPoints = hair::strandControlPoints(basis, s.counts), segmentCount = 0;
  for (uint32_t n : s.counts) segmentCount += n - 1;
  context.reserveMemory(
      params, "",
      (2 * controlPoints + s.points.size()) * sizeof(CurveVertex) + 3 * segmentCount * sizeof(uint32_t),
      "hair of " + std::to_string(segmentCount) + " curve segments");
  std::vector<CurveVertex> polyline(s.points.size());
  bool identity = toWorld.isIdentity();
  for (size_t i = 0; i < polyline.size(); ++i) {
    polyline[i].p = identity ? s.points[i] : toWorld.point(s.points[i]);
    polyline[i].radius = float(radii[i] * scale);
  }
  // Only the attributes stay; the points now live in the curves.
  s.points = {};
  radii = {};
  s.radii = {};
  hair::StrandCurves curves = hair::strandCurves(basis, s.counts, polyline);
  polyline = {};
  std::string description = "hair: " + std::to_string(s.strandCount()) +
                            (s.strandCount() == 1 ? " strand, " : " strands, ") +
                            std::to_string(curves.segments.size()) + " " + curveTypeName(type) + " " +
                            curveBasisName(basis) + " segments, from " + source;
  s.counts = {};
  return std::make_unique<HairShape>(basis, type, std::move(curves.points), std::move(curves.segments),
                                     std::move(curves.segmentPoint), std::move(s), std::move(description));
}

}  // namespace

LANCER_REGISTER_TYPE(Shape, "hair", makeHair);

}  // namespace lancer
