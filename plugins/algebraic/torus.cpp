// "torus": the ring torus about the object-space z axis (the seed's axis for quadrics).
//
//   {"type": "torus", "major_radius": 1, "minor_radius": 0.25,
//    "transform": [{"rotate": [1,0,0,-90]}, {"translate": [0,0.25,0]}], "material": "white"}
//
// Parameters
//   major_radius  number > 0, default 1: R, the distance from the z axis to the centre of
//                 the tube.
//   minor_radius  number > 0, default 0.25: r, the radius of the tube; r < R (a ring
//                 torus; spindle and horn tori can be written as "algebraic" terms).
//   transform     list, optional (identity): any affine transform (scene format).
//   material, shading, visible_to_camera, casts_shadows, name: as for every object.
//
// The surface is F = (x^2 + y^2 + z^2 + R^2 - r^2)^2 - 4 R^2 (x^2 + y^2) = 0, F < 0 inside
// the tube. A ray is solved as this quartic in double, in object space, by the same
// code as "algebraic" (SurfaceShape for the transform, clipping and re-basing;
// poly::findRoots for the roots); only the quartic's coefficients are computed in closed
// form (ray_polynomial.h). The hit is projected exactly onto the torus (nearest point of
// the tube's centre circle, then r along the way to the point), so pError is only the
// float rounding of the world point. Normal: grad F (outward). The torus is closed: it
// is a Solid (CSG operand), crossings entering where grad F . d < 0.
//
// (u, v): u = atan2(y, x) / 2 pi, the angle around the z axis; v = atan2(z, rho - R) / 2 pi,
// the angle around the tube from its outer equator (v = 0) towards +z; both in [0, 1).
// Area: 4 pi^2 R r (times the square of a similarity's scale); under other affine
// transforms the area is integrated numerically and sampling falls back to the exact
// (slower) Crofton sampler of SurfaceShape.
#include <cmath>
#include <cstdio>
#include <string>

#include "core/geometry/shape.h"
#include "core/geometry/surface_shape.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "plugins/algebraic/ray_polynomial.h"

namespace lancer {

namespace {

inline double wrapTurn(double angle) {
  double u = angle / (2 * M_PI);
  if (u < 0) u += 1;
  return u >= 1 ? 0 : u;
}

class Torus final : public SurfaceShape {
 public:
  Torus(double R, double r, const Transform& toWorld)
      : SurfaceShape(toWorld, -box(R, r), box(R, r), /*closed=*/true), R_(R), r_(r) {
    similarity_ = toWorld.isSimilarity(&scale_);
    if (similarity_) {
      area_ = float(4 * M_PI * M_PI * R * r * scale_ * scale_);
    } else {
      // |dP/du x dP/dv| over a periodic grid: the midpoint rule converges spectrally for
      // a smooth periodic integrand.
      const int nu = 256, nv = 128;
      double sum = 0;
      for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
          double u = 2 * M_PI * (i + 0.5) / nu, v = 2 * M_PI * (j + 0.5) / nv;
          Vec3d du(-(R + r * std::cos(v)) * std::sin(u), (R + r * std::cos(v)) * std::cos(u), 0);
          Vec3d dv(-r * std::sin(v) * std::cos(u), -r * std::sin(v) * std::sin(u), r * std::cos(v));
          sum += length(cross(toWorld.vector(du), toWorld.vector(dv)));
        }
      area_ = float(sum * (2 * M_PI / nu) * (2 * M_PI / nv));
    }
  }

  void objectRoots(const Vec3d& o, const Vec3d& d, double s0, double s1, RootSink& sink) const override {
    double c[5], mag[5];
    torusQuartic(R_, r_, o, d, c, mag);
    poly::Root<double> roots[poly::kMaxDegree];
    int n = poly::findRoots(c, mag, 4, s0, s1, roots, std::min(sink.limit, poly::kMaxDegree));
    for (int i = 0; i < n; ++i)
      if (sink.add(roots[i].t, roots[i].crossing)) return;
  }

  Vec3d gradient(const Vec3d& p) const override {
    double s = 4 * (dot(p, p) + R_ * R_ - r_ * r_), k = 8 * R_ * R_;
    return {p.x * (s - k), p.y * (s - k), p.z * s};
  }

  // The nearest point of the torus: from the nearest point q of the centre circle, go r
  // towards p. On the z axis every point of the circle is nearest: take +x.
  Vec3d onSurface(const Vec3d& p, double& error) const override {
    double rho = std::hypot(p.x, p.y);
    Vec3d q = rho > 0 ? Vec3d(p.x * R_ / rho, p.y * R_ / rho, 0) : Vec3d(R_, 0, 0);
    Vec3d w = p - q;
    double len = length(w);
    Vec3d n = len > 0 ? w / len : Vec3d(q.x / R_, q.y / R_, 0);
    error = 4 * std::numeric_limits<double>::epsilon() * (R_ + r_);
    return q + n * r_;
  }

  Vec2f uvAt(const Vec3d& p) const override {
    double rho = std::hypot(p.x, p.y);
    return {float(wrapTurn(std::atan2(p.y, p.x))), float(wrapTurn(std::atan2(p.z, rho - R_)))};
  }

  // u = atan2(y, x) / 2 pi and v = atan2(z, rho - R) / 2 pi (rho = |(x, y)|), differentiated:
  // grad u = (-y, x, 0) / (2 pi rho^2); with w = rho - R,
  // grad v = (-z x / rho, -z y / rho, w) / (2 pi (w^2 + z^2)). On the z axis u is undefined
  // (gu = 0; the frame fallback of SurfaceShape, never on the torus itself).
  bool uvGradients(const Vec3d& p, Vec3d& gu, Vec3d& gv) const override {
    double rho = std::hypot(p.x, p.y), w = rho - R_, k = 2 * M_PI * (w * w + p.z * p.z);
    gu = azimuthGradient(p.x, p.y);
    gv = rho > 0 && k > 0 ? Vec3d(-p.z * p.x / rho, -p.z * p.y / rho, w) / k : Vec3d(0.0);
    return true;
  }

  // F = s^2 - 4 R^2 (x^2 + y^2), s = |p|^2 + R^2 - r^2: the Hessian is
  // 4 s I + 8 p p^T - 8 R^2 diag(1, 1, 0).
  Vec3d hessianTimes(const Vec3d& p, const Vec3d& t) const override {
    double s = dot(p, p) + R_ * R_ - r_ * r_, k = 8 * R_ * R_;
    return t * (4 * s) + p * (8 * dot(p, t)) - Vec3d(k * t.x, k * t.y, 0);
  }

  int maxRootsPerLine() const override { return 4; }

  float area() const override { return area_; }

  // Similarity: u uniform; v with density (R + r cos v) / (2 pi R), by Newton on its CDF
  // G(v) = (R v + r sin v) / (2 pi R) (monotone since r < R).
  SurfaceSample sampleArea(Vec2f u, float uPick) const override {
    if (!similarity_) return SurfaceShape::sampleArea(u, uPick);
    double phi = 2 * M_PI * double(u.x), target = 2 * M_PI * R_ * double(u.y), v = 2 * M_PI * double(u.y);
    for (int it = 0; it < 20; ++it) {
      double g = R_ * v + r_ * std::sin(v) - target, dg = R_ + r_ * std::cos(v);
      double step = g / dg;
      v = std::clamp(v - step, 0.0, 2 * M_PI);
      if (std::abs(step) < 1e-14) break;
    }
    double rho = R_ + r_ * std::cos(v);
    Vec3d p(rho * std::cos(phi), rho * std::sin(phi), r_ * std::sin(v));
    SurfaceHit h = hitAt(p);
    return {h.p, h.pError, h.ng};
  }

  std::string describe() const override {
    char text[96];
    std::snprintf(text, sizeof text, "torus (R %g, r %g)", R_, r_);
    return text;
  }

 private:
  // The object box, a hair wider than the torus so that rays along its faces (tangent
  // to the outer equator or the top circle) are not clipped away.
  static Vec3d box(double R, double r) { return Vec3d(R + r, R + r, r) * (1 + 1e-6); }

  double R_, r_, scale_ = 1;
  bool similarity_ = true;
};

std::unique_ptr<Shape> makeTorus(const Params& params, BuildContext&) {
  double R = params.positive("major_radius", 1.0);
  double r = params.positive("minor_radius", 0.25);
  if (!(r < R)) {
    char text[128];
    std::snprintf(text, sizeof text, "expected minor_radius < major_radius (a ring torus), got %g >= %g", r,
                  R);
    params.fail("minor_radius", text);
  }
  return std::make_unique<Torus>(R, r, readTransform(params, "transform"));
}

}  // namespace

LANCER_REGISTER_TYPE(Shape, "torus", makeTorus);

}  // namespace lancer
