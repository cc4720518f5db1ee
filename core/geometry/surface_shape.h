// SurfaceShape: what "algebraic", "torus" (plugin algebraic) and "implicit" (plugin
// implicit) share, so it lives in core: a surface F(p) = 0 in object space, clipped to an object-space box,
// placed by an affine transform, put into Embree as user geometry, and (when closed,
// F < 0 inside) a Solid for CSG. Header-only: each plugin compiles its own copy.
//
// A world ray o + t d is taken to object space in double (O + t D, D = M^-1 d), the
// direction made unit (u = D / |D|, sigma = t |D|), clipped to the box by the slab
// test, and re-based at the middle of the clipped chord: the surface's own root finder
// solves F(B + s u) = 0 with B = O + sigma_m u and |s| at most half the chord. Near its
// own origin the polynomial of a surface is well scaled whatever the distance of the
// ray's origin (a torus 1e5 units away, or a camera far from the object), which is what
// keeps the coefficients of the polynomial in s exact to a few ulps of their size.
//
// Embree keeps t in float; intersect() stores the rest of the double root,
// t - float(t), in RayHit::u, and surfaceHit() adds it back, so the hit is recomputed
// on the ray to double precision. The point is then moved onto the surface by the
// shape's own projection (exact for the torus, Newton for polynomials), and pError is
// the float rounding of the world point plus the projection's remaining distance
// carried through the transform.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <vector>

#include "core/geometry/solid.h"
#include "core/geometry/surface_derivatives.h"
#include "core/math/float_error.h"
#include "core/math/transform.h"

namespace lancer {

// Receives the roots along a ray in increasing order; returns true to stop. `limit`: how
// many roots the receiver can use at most (1 for a closest hit), so a solver that finds
// its roots in order may stop there.
struct RootSink {
  virtual ~RootSink() = default;
  virtual bool add(double s, bool crossing) = 0;
  int limit = 1 << 30;
};

class SurfaceShape : public Shape, public UserGeometry, public Solid {
 public:
  SurfaceShape(const Transform& toWorld, const Vec3d& lo, const Vec3d& hi, bool closed)
      : toWorld_(toWorld), toObject_(toWorld.inverse()), lo_(lo), hi_(hi), closed_(closed) {
    worldLo_ = Vec3d(std::numeric_limits<double>::infinity());
    worldHi_ = -worldLo_;
    for (int c = 0; c < 8; ++c) {
      Vec3d p = toWorld.point(Vec3d(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z));
      worldLo_ = min(worldLo_, p);
      worldHi_ = max(worldHi_, p);
    }
    const auto& m = toWorld.matrix();
    for (int i = 0; i < 3; ++i)
      rowAbs_[i] = std::abs(m[4 * i]) + std::abs(m[4 * i + 1]) + std::abs(m[4 * i + 2]);
  }

  // ---- what a surface provides, in object space ----
  // Roots of F(o + s d) = 0 with s0 < s < s1 (d unit), in increasing order, until sink stops.
  virtual void objectRoots(const Vec3d& o, const Vec3d& d, double s0, double s1, RootSink& sink) const = 0;
  virtual Vec3d gradient(const Vec3d& p) const = 0;
  // p moved onto the surface as well as the method allows; `error` bounds the distance
  // left between the result and the true surface (object units).
  virtual Vec3d onSurface(const Vec3d& p, double& error) const = 0;
  virtual Vec2f uvAt(const Vec3d& p) const = 0;
  // The gradients of uvAt's u and v at p (object space, from their definitions), for the
  // tangents dpdu, dpdv; false (the default): no derivatives, they stay zero.
  virtual bool uvGradients(const Vec3d& /*p*/, Vec3d& /*gu*/, Vec3d& /*gv*/) const { return false; }
  // The Hessian of F at p times t, for dndu, dndv. The default takes central differences of
  // gradient() (exact gradients: a step of 1e-5 box diagonals leaves ~1e-10 relative).
  virtual Vec3d hessianTimes(const Vec3d& p, const Vec3d& t) const {
    double len = length(t);
    if (!(len > 0)) return Vec3d(0.0);
    double h = 1e-5 * length(hi_ - lo_);
    Vec3d step = t * (h / len);
    return (gradient(p + step) - gradient(p - step)) * (len / (2 * h));
  }
  // The most roots a line can have (the degree of a polynomial); bounds Crofton sampling.
  virtual int maxRootsPerLine() const = 0;

  // The roots t (world parameter) of a world ray in (tMin, tMax), in increasing order:
  // visit(t, crossing) returns true to stop; it is called at most `limit` times.
  template <typename Visit>
  void worldRoots(const Vec3d& o, const Vec3d& d, double tMin, double tMax, Visit&& visit,
                  int limit = 1 << 30) const {
    Vec3d O = toObject_.point(o), D = toObject_.vector(d);
    double L = length(D);
    if (!(L > 0) || !std::isfinite(L)) return;
    Vec3d u = D / L;
    double s0 = tMin * L, s1 = tMax * L;
    bool boxStart = false, boxEnd = false;  // which limits are box faces
    for (int i = 0; i < 3; ++i) {           // slab test; a ray parallel to a slab keeps its side
      if (u[i] == 0) {
        if (O[i] < lo_[i] || O[i] > hi_[i]) return;
        continue;
      }
      double a = (lo_[i] - O[i]) / u[i], b = (hi_[i] - O[i]) / u[i];
      if (a > b) std::swap(a, b);
      if (a > s0) s0 = a, boxStart = true;
      if (b < s1) s1 = b, boxEnd = true;
    }
    if (!(s0 <= s1)) return;
    double sm = 0.5 * (s0 + s1);
    Vec3d base = O + u * sm;
    // Roots inside the solver's interval are inside the ray's: the rounding of the change
    // of variable is absorbed by clamping; a root on a widened box margin beyond the ray's
    // limit is dropped.
    struct Adapter final : RootSink {
      Visit& visit;
      double sm, L, tMin, tMax;
      bool widenedStart, widenedEnd;
      Adapter(Visit& v, double m, double l, double a, double b, bool ws, bool we)
          : visit(v), sm(m), L(l), tMin(a), tMax(b), widenedStart(ws), widenedEnd(we) {}
      bool add(double s, bool crossing) override {
        double t = (sm + s) / L;
        if (!(t > tMin)) {
          if (widenedStart) return false;
          t = std::nextafter(tMin, tMax);
        }
        if (!(t < tMax)) {
          if (widenedEnd) return false;
          t = std::nextafter(tMax, tMin);
        }
        return visit(t, crossing);
      }
    } adapter(visit, sm, L, tMin, tMax, boxStart, boxEnd);
    adapter.limit = limit;
    // Widen the open interval by a few ulps at box faces so that a root exactly on a face
    // is kept; at the ray's own limits the interval stays as it is, so that every root
    // the solver reports passes the adapter's check (which only absorbs the rounding of
    // the change of variable) and a limited search cannot stop on a rejected root.
    double w = 4 * std::numeric_limits<double>::epsilon() * (std::abs(s0 - sm) + std::abs(sm));
    objectRoots(base, u, s0 - sm - (boxStart ? w : 0), s1 - sm + (boxEnd ? w : 0), adapter);
  }

  // ---- Shape ----
  uint32_t attach(EmbreeScene& scene, uint32_t mask) override { return scene.addUserGeometry(this, 1, mask); }

  SurfaceHit surfaceHit(const Ray& ray, const RayHit& hit) const override {
    double t = double(hit.t) + double(hit.u);
    return hitAt(toObject_.point(Vec3d(ray.origin) + Vec3d(ray.direction) * t), true);
  }

  const Solid* solid() const override { return closed_ ? this : nullptr; }

  // Area by Crofton's formula: isotropic uniform lines meeting the bounding sphere (radius
  // Rb) meet the surface on average E[n] = 2 A / (4 pi Rb^2) times, so A = 2 pi Rb^2 E[n],
  // estimated from 16384 fixed lines (about 1% for a surface filling its box). Any
  // transform: the lines are drawn in world space.
  float area() const override {
    std::call_once(areaOnce_, [this] {
      uint64_t state = 0x9e3779b97f4a7c15ull;
      const int lines = 16384;
      long total = 0;
      for (int i = 0; i < lines; ++i) {
        std::vector<double> ts;
        lineRoots(state, ts);
        total += long(ts.size());
        observedMaxRoots_ = std::max(observedMaxRoots_, int(ts.size()));
      }
      double rb = 0.5 * length(worldHi_ - worldLo_);
      area_ = float(2 * M_PI * rb * rb * double(total) / lines);
    });
    return area_;
  }

  // Uniform by area: Crofton again. A uniform line meets each patch dA with probability
  // proportional to dA; taking its k-th root for k uniform in [0, N) (N >= the most roots
  // of a line), and drawing another line when k >= n, gives every point of the surface
  // the same density. The lines come from a generator seeded by (u, uPick).
  SurfaceSample sampleArea(Vec2f u, float uPick) const override {
    area();  // sets observedMaxRoots_
    int cap = std::max(maxRootsPerLine(), observedMaxRoots_);
    uint64_t state =
        (uint64_t(floatToBits(u.x)) << 32) ^ (uint64_t(floatToBits(u.y)) << 7) ^ floatToBits(uPick);
    std::vector<double> ts;
    for (int attempt = 0; attempt < 4096; ++attempt) {
      Vec3d o, d;
      lineRoots(state, ts, &o, &d);
      int k = int(nextUniform(state) * cap);
      if (k >= int(ts.size())) continue;
      SurfaceHit h = hitAt(toObject_.point(o + d * ts[k]));
      return {h.p, h.pError, h.ng};
    }
    SurfaceHit h = hitAt(0.5 * (lo_ + hi_));  // not reached for a surface of non-zero area
    return {h.p, h.pError, h.ng};
  }

  // ---- UserGeometry ----
  void bounds(uint32_t, Vec3f& lo, Vec3f& hi) const override {
    lo = Vec3f(worldLo_);
    hi = Vec3f(worldHi_);
    for (int i = 0; i < 3; ++i) {
      lo[i] = nextFloatDown(lo[i]);
      hi[i] = nextFloatUp(hi[i]);
    }
  }

  bool intersect(uint32_t, const Ray& ray, RayHit& hit) const override {
    double found = -1;
    float tMinF = ray.tMin, tMaxF = hit.t;
    worldRoots(
        Vec3d(ray.origin), Vec3d(ray.direction), double(ray.tMin), double(hit.t),
        [&](double t, bool) {
          found = t;
          return true;
        },
        1);
    // Embree keeps a float, which must stay inside the ray's interval: a root within half
    // an ulp above tMin is stored as the next float up.
    float tf = std::max(float(found), nextFloatUp(tMinF));
    if (found < 0 || !(tf < tMaxF)) return false;
    hit.t = tf;
    hit.u = float(found - double(hit.t));
    hit.v = 0;
    Vec3d p = toObject_.point(Vec3d(ray.origin) + Vec3d(ray.direction) * found);
    hit.ng = Vec3f(worldNormal(p));
    return true;
  }

  // ---- Solid ----
  void crossings(const Vec3d& origin, const Vec3d& direction, double tMin, double tMax,
                 std::vector<Crossing>& out) const override {
    Vec3d D = toObject_.vector(direction);
    worldRoots(origin, direction, tMin, tMax, [&](double t, bool crossing) {
      if (!crossing) return false;  // a tangent touch does not change inside and outside
      Vec3d p = toObject_.point(origin + direction * t);
      Vec3d g = gradient(p);
      Crossing c;
      c.t = t;
      c.entering = dot(g, D) < 0;  // dF/dt < 0: from F > 0 (outside) to F < 0 (inside)
      c.normal = worldNormal(p);
      c.uv = uvAt(p);
      out.push_back(c);
      return false;
    });
  }

  void solidBounds(Vec3d& lower, Vec3d& upper) const override {
    lower = worldLo_;
    upper = worldHi_;
  }

  SurfaceHit crossingHit(const Vec3d& origin, const Vec3d& direction, const Crossing& c) const override {
    return hitAt(toObject_.point(origin + direction * c.t), true);
  }

  // ---- helpers ----
  // The unit outward normal in world space at an object-space point (grad F through the
  // inverse transpose); a singular point (grad F = 0) gets +z of object space.
  Vec3d worldNormal(const Vec3d& p) const {
    Vec3d n = toWorld_.normal(gradient(p));
    double len = length(n);
    if (!(len > 0) || !std::isfinite(len)) n = toWorld_.normal(Vec3d(0, 0, 1)), len = length(n);
    return n / len;
  }

  // withDerivatives: also dpdu, dpdv, dndu, dndv (shading hits; area samples skip them).
  SurfaceHit hitAt(const Vec3d& objectPoint, bool withDerivatives = false) const {
    double err = 0;
    Vec3d q = onSurface(objectPoint, err);
    Vec3d pw = toWorld_.point(q);
    SurfaceHit s;
    s.p = Vec3f(pw);
    // Rounding of the world point to float, the transform's own rounding (a few double
    // ulps), and the surface's remaining distance carried through the linear part.
    Vec3f transformed = Vec3f(abs(pw) * (8 * std::numeric_limits<double>::epsilon()));
    for (int i = 0; i < 3; ++i) transformed[i] += float(rowAbs_[i] * err);
    s.pError = abs(s.p) * gamma(2) + transformed;
    s.ng = Vec3f(worldNormal(q));
    s.ns = s.ng;
    s.uv = uvAt(q);
    s.objectP = Vec3f(q);
    s.primId = 0;
    if (withDerivatives) derivatives(q, s);
    return s;
  }

  // dpdu, dpdv from the gradients of u, v and of F (surface_derivatives.h), carried to world
  // space as vectors; where (u, v) is singular (on the azimuth's axis, or where the surface
  // is horizontal and v is a height) an orthonormal frame of ng scaled by the world box's
  // diagonal. dndu, dndv: the world normal is m / |m| with m = N grad F (N the inverse
  // transpose), so along an object tangent t, dm = N H t (H the Hessian of F). At a
  // singular point of F (grad F = 0) the normal is fixed: zero.
  void derivatives(const Vec3d& q, SurfaceHit& s) const {
    Vec3d gu, gv, du, dv;
    if (!uvGradients(q, gu, gv)) return;
    Vec3d g = gradient(q), m = toWorld_.normal(g);
    bool regular = length(m) > 0 && isFinite(m);
    if (!regular || !tangentsFromUvGradients(g, gu, gv, du, dv)) {
      Vec3d wu, wv;
      tangentFrame(worldNormal(q), length(worldHi_ - worldLo_), wu, wv);
      du = toObject_.vector(wu);
      dv = toObject_.vector(wv);
    }
    s.dpdu = Vec3f(toWorld_.vector(du));
    s.dpdv = Vec3f(toWorld_.vector(dv));
    if (!regular) return;
    s.dndu = Vec3f(unitVectorDerivative(m, toWorld_.normal(hessianTimes(q, du))));
    s.dndv = Vec3f(unitVectorDerivative(m, toWorld_.normal(hessianTimes(q, dv))));
  }

  const Transform& toWorld() const { return toWorld_; }
  const Transform& toObject() const { return toObject_; }
  const Vec3d& boxLo() const { return lo_; }
  const Vec3d& boxHi() const { return hi_; }

 protected:
  // The (u, v) of "algebraic" and "implicit": u the angle about the box centre's z axis,
  // atan2(y - cy, x - cx) / 2 pi in [0, 1); v = (z - min.z) / (max.z - min.z).
  Vec2f axialUv(const Vec3d& p) const {
    Vec3d c = 0.5 * (lo_ + hi_);
    double u = std::atan2(p.y - c.y, p.x - c.x) / (2 * M_PI);
    if (u < 0) u += 1;
    if (u >= 1) u = 0;
    return {float(u), float(std::clamp((p.z - lo_.z) / (hi_.z - lo_.z), 0.0, 1.0))};
  }
  bool axialUvGradients(const Vec3d& p, Vec3d& gu, Vec3d& gv) const {
    Vec3d c = 0.5 * (lo_ + hi_);
    gu = azimuthGradient(p.x - c.x, p.y - c.y);
    gv = Vec3d(0, 0, 1 / (hi_.z - lo_.z));
    return true;
  }

  static double nextUniform(uint64_t& state) {  // splitmix64
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return double(z >> 11) * 0x1.0p-53;
  }

  // One isotropic uniform line meeting the world bounding sphere, and its roots.
  void lineRoots(uint64_t& state, std::vector<double>& ts, Vec3d* origin = nullptr,
                 Vec3d* dir = nullptr) const {
    Vec3d c = 0.5 * (worldLo_ + worldHi_);
    double rb = 0.5 * length(worldHi_ - worldLo_);
    double z = 1 - 2 * nextUniform(state), phi = 2 * M_PI * nextUniform(state);
    double sz = std::sqrt(std::max(0.0, 1 - z * z));
    Vec3d d(sz * std::cos(phi), sz * std::sin(phi), z);
    // An orthonormal basis (s, t) of the plane across d (Duff et al. 2017, in double).
    double sign = std::copysign(1.0, d.z), ka = -1 / (sign + d.z), kb = d.x * d.y * ka;
    Vec3d s(1 + sign * d.x * d.x * ka, sign * kb, -sign * d.x), t(kb, sign + d.y * d.y * ka, -d.y);
    double rr = rb * std::sqrt(nextUniform(state)), a = 2 * M_PI * nextUniform(state);
    Vec3d o = c + s * (rr * std::cos(a)) + t * (rr * std::sin(a)) - d * (1.01 * rb);
    ts.clear();
    worldRoots(o, d, 0.0, 2.02 * rb, [&](double tt, bool) {
      ts.push_back(tt);
      return false;
    });
    if (origin) *origin = o;
    if (dir) *dir = d;
  }

  Transform toWorld_, toObject_;
  Vec3d lo_, hi_, worldLo_, worldHi_;
  double rowAbs_[3] = {1, 1, 1};
  bool closed_ = false;
  mutable std::once_flag areaOnce_;
  mutable float area_ = 0;
  mutable int observedMaxRoots_ = 0;
};

}  // namespace lancer
