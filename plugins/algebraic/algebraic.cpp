// "algebraic": the polynomial surface F(x, y, z) = sum a_ijk x^i y^j z^k = 0 (the seed's
// 3.4.2.5), in object space, clipped to a box, placed by a transform.
//
//   {"type": "algebraic", "terms": [[1, 2,0,0], [1, 0,2,0], [1, 0,0,2], [-1, 0,0,0]],
//    "bounds": {"min": [-1.1,-1.1,-1.1], "max": [1.1,1.1,1.1]}, "closed": true}
//   is the unit sphere x^2 + y^2 + z^2 - 1 = 0.
//
// Parameters
//   terms      list, required: one [a, i, j, k] per term a x^i y^j z^k; a any number, i, j,
//              k non-negative integers with i + j + k <= 8 (the degree limit). Terms with
//              the same exponents add up; zero terms are dropped; the polynomial must not
//              be constant.
//   bounds     {"min": [x,y,z], "max": [x,y,z]}, required: the object-space box the surface
//              is clipped to (max > min on every axis). Only the part inside is visible.
//   closed     boolean, default false: declares that the clipped surface bounds a solid
//              (F < 0 inside), so that it can be a CSG operand (Solid). Only say so when the
//              surface really is closed inside the box (a sphere, a torus, a blob-like
//              quartic); the renderer does not check it.
//   transform  list, optional (identity): any affine transform (scene format).
//   material, shading, visible_to_camera, casts_shadows, name: as for every object.
//
// Intersection: F along the ray, re-based near the middle of its chord through the box
// (SurfaceShape), is a polynomial in s of degree n whose coefficients are computed in
// double by binomial expansion of every power, term by term (ray_polynomial.h); its real
// roots in the chord are isolated by the derivative chain and refined by safeguarded
// Newton (polynomial.h; docs/geometry.md says why not Sturm). Normal: grad F, evaluated
// in double, F > 0 taken as outside. The hit point is pulled onto the surface by Newton
// steps along grad F (p -= F grad F / |grad F|^2, kept only while |F| decreases), and its
// pError adds |F| / |grad F| plus the rounding bound of F, over |grad F|.
//
// (u, v): u the angle about the box centre's z axis, atan2(y - cy, x - cx) / 2 pi in
// [0, 1); v = (z - min.z) / (max.z - min.z). Area (for emitters): Crofton's formula from
// 16384 lines, about 1%; area sampling is exact (SurfaceShape).
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <tuple>

#include "core/geometry/shape.h"
#include "core/geometry/surface_shape.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "plugins/algebraic/ray_polynomial.h"

namespace lancer {

namespace {

class Algebraic final : public SurfaceShape {
 public:
  Algebraic(std::vector<Term> terms, int degree, const Vec3d& lo, const Vec3d& hi, bool closed,
            const Transform& toWorld)
      : SurfaceShape(toWorld, lo, hi, closed), terms_(std::move(terms)), degree_(degree) {
    for (const Term& t : terms_) {
      // grad F, term by term: d/dx a x^i y^j z^k = a i x^(i-1) y^j z^k, and so on.
      if (t.i > 0) dx_.push_back({t.a * t.i, t.i - 1, t.j, t.k});
      if (t.j > 0) dy_.push_back({t.a * t.j, t.i, t.j - 1, t.k});
      if (t.k > 0) dz_.push_back({t.a * t.k, t.i, t.j, t.k - 1});
    }
    // The Hessian's entries, by differentiating the gradient's terms once more.
    for (const Term& t : dx_) {
      if (t.i > 0) dxx_.push_back({t.a * t.i, t.i - 1, t.j, t.k});
      if (t.j > 0) dxy_.push_back({t.a * t.j, t.i, t.j - 1, t.k});
      if (t.k > 0) dxz_.push_back({t.a * t.k, t.i, t.j, t.k - 1});
    }
    for (const Term& t : dy_) {
      if (t.j > 0) dyy_.push_back({t.a * t.j, t.i, t.j - 1, t.k});
      if (t.k > 0) dyz_.push_back({t.a * t.k, t.i, t.j, t.k - 1});
    }
    for (const Term& t : dz_)
      if (t.k > 0) dzz_.push_back({t.a * t.k, t.i, t.j, t.k - 1});
  }

  void objectRoots(const Vec3d& o, const Vec3d& d, double s0, double s1, RootSink& sink) const override {
    double c[poly::kMaxDegree + 1], mag[poly::kMaxDegree + 1];
    expandTerms(terms_, degree_, o, d, c, mag);
    poly::Root<double> roots[poly::kMaxDegree];
    int n = poly::findRoots(c, mag, degree_, s0, s1, roots, std::min(sink.limit, poly::kMaxDegree));
    for (int i = 0; i < n; ++i)
      if (sink.add(roots[i].t, roots[i].crossing)) return;
  }

  Vec3d gradient(const Vec3d& p) const override {
    double dummy;
    return {sum(dx_, p, dummy), sum(dy_, p, dummy), sum(dz_, p, dummy)};
  }

  Vec3d onSurface(const Vec3d& p, double& error) const override {
    double diag = length(boxHi() - boxLo());
    double mag = 0, f = sum(terms_, p, mag);
    Vec3d q = p;
    for (int it = 0; it < 3 && f != 0; ++it) {
      Vec3d g = gradient(q);
      double g2 = dot(g, g);
      if (!(g2 > 0)) break;
      Vec3d step = g * (f / g2);
      if (!(length(step) < 1e-6 * diag)) break;  // not a small correction: keep the ray's point
      double m2 = 0, f2 = sum(terms_, q - step, m2);
      if (!(std::abs(f2) < std::abs(f))) break;
      q = q - step;
      f = f2;
      mag = m2;
    }
    double g = length(gradient(q));
    // Rounding of F itself: K eps sum |a x^i y^j z^k|, with K as in poly::errorBound.
    double bound = (8 * degree_ + 16) * std::numeric_limits<double>::epsilon() * mag;
    error = g > 0 ? (std::abs(f) + bound) / g : 1e-4 * diag;
    error = std::min(error, 1e-4 * diag);
    return q;
  }

  Vec2f uvAt(const Vec3d& p) const override { return axialUv(p); }
  bool uvGradients(const Vec3d& p, Vec3d& gu, Vec3d& gv) const override {
    return axialUvGradients(p, gu, gv);
  }

  // The Hessian of F times t, term by term from the second-derivative lists.
  Vec3d hessianTimes(const Vec3d& p, const Vec3d& t) const override {
    double dummy;
    double xx = sum(dxx_, p, dummy), yy = sum(dyy_, p, dummy), zz = sum(dzz_, p, dummy);
    double xy = sum(dxy_, p, dummy), xz = sum(dxz_, p, dummy), yz = sum(dyz_, p, dummy);
    return {xx * t.x + xy * t.y + xz * t.z, xy * t.x + yy * t.y + yz * t.z, xz * t.x + yz * t.y + zz * t.z};
  }

  int maxRootsPerLine() const override { return degree_; }

  std::string describe() const override {
    return "algebraic (degree " + std::to_string(degree_) + ", " + std::to_string(terms_.size()) + " terms)";
  }

 private:
  // sum a x^i y^j z^k at p, and in mag the sum of the magnitudes of the terms.
  double sum(const std::vector<Term>& terms, const Vec3d& p, double& mag) const {
    double px[poly::kMaxDegree + 1], py[poly::kMaxDegree + 1], pz[poly::kMaxDegree + 1];
    px[0] = py[0] = pz[0] = 1;
    for (int k = 1; k <= degree_; ++k) {
      px[k] = px[k - 1] * p.x;
      py[k] = py[k - 1] * p.y;
      pz[k] = pz[k - 1] * p.z;
    }
    double s = 0;
    mag = 0;
    for (const Term& t : terms) {
      double v = t.a * px[t.i] * py[t.j] * pz[t.k];
      s += v;
      mag += std::abs(v);
    }
    return s;
  }

  std::vector<Term> terms_, dx_, dy_, dz_, dxx_, dxy_, dxz_, dyy_, dyz_, dzz_;
  int degree_;
};

std::unique_ptr<Shape> makeAlgebraic(const Params& params, BuildContext&) {
  const Json& list = params.raw("terms");
  if (!list.is_array() || list.empty())
    params.fail("terms", "expected a non-empty list of [a, i, j, k] terms, got " + describeJson(list));
  std::map<std::tuple<int, int, int>, double> merged;  // exponents -> summed coefficient
  for (size_t n = 0; n < list.size(); ++n) {
    const Json& t = list[n];
    std::string key = "terms[" + std::to_string(n) + "]";
    auto bad = [&](const std::string& why) { params.fail(key, why + ", got " + describeJson(t)); };
    if (!t.is_array() || t.size() != 4) bad("expected [a, i, j, k]");
    if (!t[0].is_number() || !std::isfinite(t[0].get<double>())) bad("expected a finite coefficient first");
    int e[3];
    for (int c = 0; c < 3; ++c) {
      const Json& x = t[c + 1];
      if (!x.is_number_integer() || x.get<long>() < 0 || x.get<long>() > poly::kMaxDegree)
        bad("expected exponents i, j, k as integers from 0 to " + std::to_string(poly::kMaxDegree));
      e[c] = int(t[c + 1].get<long>());
    }
    if (e[0] + e[1] + e[2] > poly::kMaxDegree)
      bad("degree " + std::to_string(e[0] + e[1] + e[2]) + " exceeds the maximum " +
          std::to_string(poly::kMaxDegree));
    merged[{e[0], e[1], e[2]}] += t[0].get<double>();
  }
  std::vector<Term> terms;
  int degree = 0;
  for (const auto& [e, a] : merged) {
    if (a == 0) continue;
    terms.push_back({a, std::get<0>(e), std::get<1>(e), std::get<2>(e)});
    degree = std::max(degree, std::get<0>(e) + std::get<1>(e) + std::get<2>(e));
  }
  if (degree == 0) params.fail("terms", "the polynomial is constant: no surface");

  Params box = params.object("bounds");
  Vec3d lo(box.vec3("min")), hi(box.vec3("max"));
  box.finish();
  if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z)) params.fail("bounds", "expected max > min on every axis");
  bool closed = params.boolean("closed", false);
  return std::make_unique<Algebraic>(std::move(terms), degree, lo, hi, closed,
                                     readTransform(params, "transform"));
}

}  // namespace

LANCER_REGISTER_TYPE(Shape, "algebraic", makeAlgebraic);

}  // namespace lancer
