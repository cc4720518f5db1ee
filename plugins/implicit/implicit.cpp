// "implicit": a surface F(x, y, z) = 0 (the seed's 3.4.2.6), F < 0 inside, given as an
// expression or as blobs, intersected by sphere tracing with a Lipschitz bound.
//
//   {"type": "implicit", "expression": "sqrt(x*x + y*y + z*z) - 1", "lipschitz": 1,
//    "bounds": {"min": [-1.1,-1.1,-1.1], "max": [1.1,1.1,1.1]}, "tolerance": 1e-4}
//   {"type": "implicit", "threshold": 0.5, "blobs": [
//      {"center": [-0.4,0,0], "radius": 1}, {"center": [0.4,0,0], "radius": 1, "strength": 1}]}
//
// Parameters (exactly one of expression and blobs)
//   expression  string: F in x, y, z (object space) with + - * / ^, parentheses, unary
//               minus, numbers (1, 2.5, .5, 1e-3) and sqrt abs sin cos exp (one argument),
//               min max (two). Errors name the column: "column 7: unexpected character '$'".
//   blobs       list of {"center": [x,y,z], "radius": R > 0, "strength": s (default 1)}: the
//               soft objects of Wyvill, McPheeters and Wyvill (1986), field
//               F(p) = threshold - sum_i s_i C(|p - c_i| / R_i) with
//               C(r) = 1 - 4/9 r^6 + 17/9 r^4 - 22/9 r^2 for r < 1, 0 beyond (C(0) = 1,
//               C(1) = C'(1) = 0: smooth, compact support). One blob of strength 1 at
//               threshold 0.5 is a sphere of radius R/2 exactly (C(1/2) = 1/2). Negative
//               strengths carve.
//   threshold   number > 0, default 0.5 (blobs only): the iso-value.
//   bounds      {"min": [x,y,z], "max": [x,y,z]}: the object-space box the surface is
//               clipped to and searched in. Required for an expression; for blobs the
//               default is the union of the blobs' support boxes (c - R, c + R).
//   lipschitz   number > 0: L with |F(p) - F(q)| <= L |p - q| inside the bounds. For blobs
//               the default is the derived sum_i |s_i| 1.5834 / R_i (the steepest slope of
//               C). For an expression the default is an estimate, 1.5 x the largest |grad F|
//               on a 25^3 lattice of the bounds, noted in the render report: it is not a
//               guarantee; give L for a guarantee (1 for a true signed distance).
//   tolerance   number > 0, default 1e-4 (object units): the accuracy knob (see below).
//   max_steps   integer >= 1, default 10000: the most field evaluations of one march; a
//               ray that needs more is a miss.
//   transform   list, optional (identity): any affine transform (scene format).
//   material, shading, visible_to_camera, casts_shadows, name: as for every object.
//
// Sphere tracing (Hart 1996), in object space along the unit direction, from the ray's
// entry into the bounds: at a point where F = f, no surface lies closer than |f| / L, so
// the march steps by max(|f| / L, tolerance). A sign change of F between two steps
// brackets a crossing, bisected until the bracket is shorter than tolerance; the hit is
// its midpoint. Guarantees (with a true L): no crossing is missed except where the ray
// passes through a part of the solid (or of the outside) shorter than tolerance along
// the ray; each reported hit lies within tolerance / 2 of a true crossing along the ray.
// Interval arithmetic would prove the same without L, at several times the cost per step
// for these expressions; sphere tracing was chosen for its simplicity and its cost.
// Normal: grad F by forward-mode automatic differentiation (dual numbers) for
// expressions, analytically for blobs, so no step size enters it. pError includes the
// tolerance, so spawned rays start on the correct side. The shape is a Solid (CSG
// operand) when the bounds enclose the surface (F > 0 on the box faces).
// (u, v): u the angle about the box centre's z axis in [0, 1), v = (z - min.z) / (max.z - min.z).
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "core/geometry/shape.h"
#include "core/geometry/surface_shape.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "plugins/implicit/expression.h"

namespace lancer {

namespace {

class Field {
 public:
  virtual ~Field() = default;
  virtual double value(const Vec3d& p) const = 0;
  virtual Vec3d gradient(const Vec3d& p) const = 0;
};

class ExpressionField final : public Field {
 public:
  explicit ExpressionField(implicit::Expression e) : e_(std::move(e)) {}
  double value(const Vec3d& p) const override { return e_.value(p); }
  Vec3d gradient(const Vec3d& p) const override { return e_.dual(p).g; }

 private:
  implicit::Expression e_;
};

struct Blob {
  Vec3d center;
  double radius, strength;
};

// Wyvill's C as a polynomial in q = r^2 / R^2, and its derivative in q.
inline double wyvill(double q) {
  return q >= 1 ? 0 : 1 + q * (-22.0 / 9 + q * (17.0 / 9 - q * 4.0 / 9));
}
inline double wyvillDq(double q) {
  return q >= 1 ? 0 : -22.0 / 9 + q * (34.0 / 9 - q * 4.0 / 3);
}

// max over r in [0, 1] of |dC/dr| = |2 r C'(r^2)|: where d^2C/dr^2 = 0, at
// r^2 = (204 - sqrt(204^2 - 4 120 44)) / 240 (about 0.2535), giving 1.5834.
inline double wyvillSlope() {
  double q = (204 - std::sqrt(204.0 * 204 - 4 * 120 * 44)) / 240;
  return std::abs(2 * std::sqrt(q) * wyvillDq(q));
}

class BlobField final : public Field {
 public:
  BlobField(std::vector<Blob> blobs, double threshold) : blobs_(std::move(blobs)), threshold_(threshold) {}
  double value(const Vec3d& p) const override {
    double s = threshold_;
    for (const Blob& b : blobs_)
      s -= b.strength * wyvill(lengthSquared(p - b.center) / (b.radius * b.radius));
    return s;
  }
  Vec3d gradient(const Vec3d& p) const override {
    Vec3d g;
    for (const Blob& b : blobs_) {
      double r2 = b.radius * b.radius;
      g -= (p - b.center) * (b.strength * wyvillDq(lengthSquared(p - b.center) / r2) * 2 / r2);
    }
    return g;
  }
  double lipschitz() const {
    double L = 0;
    for (const Blob& b : blobs_) L += std::abs(b.strength) * wyvillSlope() / b.radius;
    return L;
  }

 private:
  std::vector<Blob> blobs_;
  double threshold_;
};

class Implicit final : public SurfaceShape {
 public:
  Implicit(std::unique_ptr<Field> field, const Vec3d& lo, const Vec3d& hi, double lipschitz, double tolerance,
           int maxSteps, const Transform& toWorld, std::string what)
      : SurfaceShape(toWorld, lo, hi, /*closed=*/true),
        field_(std::move(field)),
        L_(lipschitz),
        tol_(tolerance),
        maxSteps_(maxSteps),
        what_(std::move(what)) {}

  // The march of the header comment: steps of max(|f| / L, tol), bisection of every
  // sign change down to a bracket shorter than tol.
  void objectRoots(const Vec3d& o, const Vec3d& d, double s0, double s1, RootSink& sink) const override {
    double s = s0, f = field_->value(o + d * s);
    int evaluations = 1;
    while (s < s1 && evaluations < maxSteps_) {
      double sn = std::min(s + std::max(std::abs(f) / L_, tol_), s1);
      double fn = field_->value(o + d * sn);
      ++evaluations;
      if ((f < 0) != (fn < 0)) {
        double a = s, b = sn;
        bool negativeAtA = f < 0;
        while (b - a > tol_ && evaluations < maxSteps_) {
          double m = 0.5 * (a + b);
          bool negative = field_->value(o + d * m) < 0;
          ++evaluations;
          (negative == negativeAtA ? a : b) = m;
        }
        if (sink.add(0.5 * (a + b), true)) return;
      }
      s = sn;
      f = fn;
    }
  }

  Vec3d gradient(const Vec3d& p) const override { return field_->gradient(p); }

  // The march's point is kept as it is (the tolerance is the user's choice of accuracy);
  // it lies within tol / 2 of the surface along the ray, hence within tol of it.
  Vec3d onSurface(const Vec3d& p, double& error) const override {
    error = tol_;
    return p;
  }

  Vec2f uvAt(const Vec3d& p) const override { return axialUv(p); }
  // dpdu, dpdv from these (u, v); dndu, dndv by SurfaceShape's central differences of the
  // exact (automatic or analytic) gradient.
  bool uvGradients(const Vec3d& p, Vec3d& gu, Vec3d& gv) const override {
    return axialUvGradients(p, gu, gv);
  }

  int maxRootsPerLine() const override { return 2; }  // at least; Crofton sampling uses the most seen
  std::string describe() const override { return "implicit (" + what_ + ")"; }
  double value(const Vec3d& p) const { return field_->value(p); }

 private:
  std::unique_ptr<Field> field_;
  double L_, tol_;
  int maxSteps_;
  std::string what_;
};

std::unique_ptr<Shape> makeImplicit(const Params& params, BuildContext& context) {
  bool hasExpression = params.has("expression"), hasBlobs = params.has("blobs");
  if (hasExpression == hasBlobs) params.fail("", "give exactly one of 'expression' and 'blobs'");
  std::unique_ptr<Field> field;
  std::string what;
  Vec3d lo, hi;
  bool haveBounds = params.has("bounds");
  if (haveBounds) {
    Params box = params.object("bounds");
    lo = Vec3d(box.vec3("min"));
    hi = Vec3d(box.vec3("max"));
    box.finish();
    if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
      params.fail("bounds", "expected max > min on every axis");
  }
  double lipschitz = 0;
  if (hasExpression) {
    std::string text = params.string("expression");
    implicit::Expression e;
    try {
      e = implicit::Expression::parse(text);
    } catch (const implicit::ParseError& error) {
      params.fail("expression", error.message);
    }
    if (!haveBounds) params.fail("bounds", "missing required key (an expression needs its object-space box)");
    if (params.has("threshold"))
      params.fail("threshold", "only blobs take a threshold (write it into the expression)");
    what = "expression, " + std::to_string(e.size()) + " operations";
    if (params.has("lipschitz")) {
      lipschitz = params.positive("lipschitz");
    } else {
      // An estimate, not a bound: 1.5 x the steepest gradient seen on a 25^3 lattice.
      double steepest = 0;
      const int n = 24;
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j)
          for (int k = 0; k <= n; ++k) {
            Vec3d p = lo + (hi - lo) * Vec3d(double(i) / n, double(j) / n, double(k) / n);
            double g = length(e.dual(p).g);
            if (std::isfinite(g)) steepest = std::max(steepest, g);
          }
      lipschitz = steepest > 0 ? 1.5 * steepest : 1.0;
      char note[160];
      std::snprintf(note, sizeof note,
                    "%s: implicit lipschitz estimated as %.4g (give 'lipschitz' for a guarantee)",
                    params.path().c_str(), lipschitz);
      context.note(note);
    }
    field = std::make_unique<ExpressionField>(std::move(e));
  } else {
    double threshold = params.positive("threshold", 0.5);
    std::vector<Blob> blobs;
    for (const Params& b : params.objects("blobs")) {
      Blob blob{Vec3d(b.vec3("center")), b.positive("radius"), b.number("strength", 1.0)};
      b.finish();
      blobs.push_back(blob);
    }
    if (blobs.empty()) params.fail("blobs", "expected at least one blob");
    if (!haveBounds) {
      lo = Vec3d(std::numeric_limits<double>::infinity());
      hi = -lo;
      for (const Blob& b : blobs) {
        lo = min(lo, b.center - Vec3d(b.radius));
        hi = max(hi, b.center + Vec3d(b.radius));
      }
    }
    auto blobField = std::make_unique<BlobField>(std::move(blobs), threshold);
    lipschitz = params.has("lipschitz") ? params.positive("lipschitz") : blobField->lipschitz();
    what = std::to_string(params.raw("blobs").size()) + " blobs";
    field = std::move(blobField);
  }
  double tolerance = params.positive("tolerance", 1e-4);
  int maxSteps = params.integer("max_steps", 10000, 1);
  return std::make_unique<Implicit>(std::move(field), lo, hi, lipschitz, tolerance, maxSteps,
                                    readTransform(params, "transform"), what);
}

}  // namespace

LANCER_REGISTER_TYPE(Shape, "implicit", makeImplicit);

}  // namespace lancer
