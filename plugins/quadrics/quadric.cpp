// "quadric": the seed's canonical quadrics (3.4.2.8) and the general quadric, clipped to a
// box and placed by any affine transform.
//
//   {"type": "quadric", "kind": "cylinder", "a": 1, "b": 1, "bounds": {"min": [-1,-1,0], "max": [1,1,2]},
//    "capped": true, "transform": [...]}
//
// Parameters
//   kind          one of the canonical forms below (object space, axis z); or give
//   coefficients  10 numbers [A,B,C,D,E,F,G,H,I,J] of
//                 A x^2 + B y^2 + C z^2 + D xy + E xz + F yz + G x + H y + I z + J = 0
//                 (exactly one of kind and coefficients).
//   a, b, c       the canonical form's scales along x, y, z (positive, default 1):
//     ellipsoid              x^2/a^2 + y^2/b^2 + z^2/c^2 - 1 = 0   (semi-axes a, b, c)
//     cylinder               x^2/a^2 + y^2/b^2 - 1 = 0             (semi-axes a, b; no c)
//     cone                   x^2/a^2 + y^2/b^2 - z^2/c^2 = 0       (semi-axes a, b at z = +-c)
//     paraboloid             x^2/a^2 + y^2/b^2 + z/c = 0           (opens towards -z as the seed's
//                                                                   x^2 + y^2 + z = 0; semi-axes a, b at z =
//                                                                   -c)
//     hyperbolic_paraboloid  x^2/a^2 - y^2/b^2 + z/c = 0
//     hyperboloid1           x^2/a^2 + y^2/b^2 - z^2/c^2 - 1 = 0   (one sheet, waist a, b at z = 0)
//     hyperboloid2           x^2/a^2 + y^2/b^2 - z^2/c^2 + 1 = 0   (two sheets, vertices z = +-c)
//   bounds        {"min": [x,y,z], "max": [x,y,z]}: the object-space box the surface is clipped to.
//                 Required except for the ellipsoid (default: its own box [-a,a]x[-b,b]x[-c,c]).
//   capped        (default false) close the clipped piece with the box faces where they lie
//                 inside {F <= 0}: the result is a closed solid (a CSG operand) for every kind.
//   transform     any affine transform (non-uniform scales and shears included).
//
// Normals are grad F (object space) carried by the inverse transpose: outward from {F <= 0}
// (away from the axis for cylinders, cones and hyperboloids of one sheet, out of the bowl of a
// paraboloid, +z-ish for the hyperbolic paraboloid). (u, v), with phi = atan2(y/b, x/a) / 2 pi
// in [0,1): ellipsoid (phi, 0.5 + asin(z/c)/pi); cylinder, cone, paraboloid, hyperboloids
// (phi, z normalised to the bounds' z range); hyperbolic paraboloid and coefficients (x, y
// normalised to the bounds); caps: the face's two other coordinates normalised, in cyclic
// order (x face: y, z; y face: z, x; z face: x, y).
//
// Intersection is in object space in double (quadric_math.h); the hit is recomputed in
// double in surfaceHit and projected onto the surface, so its error is the rounding to
// float plus a residual bound (see hitAt). Solid: the unclipped ellipsoid and every capped
// quadric.
#include <mutex>

#include "core/error.h"
#include "core/geometry/solid.h"
#include "core/geometry/surface_derivatives.h"
#include "core/math/float_error.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "plugins/quadrics/quadric_math.h"

namespace lancer {
namespace {

using quadrics::Boundary;
using quadrics::ClippedQuadric;
using quadrics::QuadricForm;

enum class Kind {
  Ellipsoid,
  Cylinder,
  Cone,
  Paraboloid,
  HyperbolicParaboloid,
  Hyperboloid1,
  Hyperboloid2,
  General
};

// A hit in double: object and world point and normal, and the world error bound.
struct HitInfo {
  Vec3d pObject, pWorld, nWorld, errorWorld;
  Vec2f uv;
};

// splitmix64: the random stream of the area estimate and the area sampler.
inline uint64_t splitmix(uint64_t& s) {
  uint64_t z = (s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
inline double uniform01(uint64_t& s) {
  return double(splitmix(s) >> 11) * 0x1.0p-53;
}

class Quadric final : public Shape, public UserGeometry, public Solid {
 public:
  Quadric(Kind kind, const ClippedQuadric& q, const Vec3d& scales, const Transform& toWorld, std::string name)
      : kind_(kind),
        q_(q),
        scales_(scales),
        toWorld_(toWorld),
        toObject_(toWorld.inverse()),
        name_(std::move(name)) {
    // World bounds: the eight transformed corners of the object box.
    worldLo_ = Vec3d(std::numeric_limits<double>::infinity());
    worldHi_ = -worldLo_;
    for (int i = 0; i < 8; ++i) {
      Vec3d c{(i & 1) ? q.upper().x : q.lower().x, (i & 2) ? q.upper().y : q.lower().y,
              (i & 4) ? q.upper().z : q.lower().z};
      Vec3d w = toWorld.point(c);
      worldLo_ = min(worldLo_, w);
      worldHi_ = max(worldHi_, w);
    }
    // Row norms of the linear part: an object-space displacement of length s moves world
    // component i by at most s |row_i|.
    const auto& m = toWorld.matrix();
    for (int i = 0; i < 3; ++i)
      rowNorm_[i] =
          std::sqrt(m[4 * i] * m[4 * i] + m[4 * i + 1] * m[4 * i + 1] + m[4 * i + 2] * m[4 * i + 2]);
  }

  uint32_t attach(EmbreeScene& scene, uint32_t mask) override { return scene.addUserGeometry(this, 1, mask); }

  void bounds(uint32_t, Vec3f& lo, Vec3f& hi) const override {
    for (int i = 0; i < 3; ++i) {  // round outwards so that float never cuts the object
      lo[i] = nextFloatDown(float(worldLo_[i]));
      hi[i] = nextFloatUp(float(worldHi_[i]));
    }
  }

  bool intersect(uint32_t, const Ray& ray, RayHit& hit) const override {
    Vec3d o = toObject_.point(Vec3d(ray.origin)), d = toObject_.vector(Vec3d(ray.direction));
    Boundary b[4];
    int n = q_.boundaries(o, d, b);
    for (int i = 0; i < n; ++i) {
      // Embree keeps t as a float: a root that rounds to tMin or below is not in range.
      float tf = float(b[i].t);
      if (!(b[i].t > ray.tMin) || !(tf > ray.tMin) || !(tf < hit.t)) continue;
      hit.t = tf;
      hit.u = float(b[i].code);  // which surface: surfaceHit recomputes this boundary
      hit.v = 0;
      // Embree's record wants a world normal, unnormalised; surfaceHit computes the exact one.
      hit.ng = Vec3f(toWorld_.normal(b[i].code ? faceNormal(b[i].code) : q_.form().gradient(o + d * b[i].t)));
      return true;
    }
    return false;
  }

  // The hit recomputed in double: the same boundaries of the same ray, the one Embree kept
  // (its surface code in hit.u, its t rounding to hit.t). Projecting the point at the float
  // t instead would leave it up to half an ulp of t from the crossing: 0.004 at t = 1e5,
  // a 1e-3 rad normal error on a unit ellipsoid there.
  SurfaceHit surfaceHit(const Ray& ray, const RayHit& hit) const override {
    Vec3d o = toObject_.point(Vec3d(ray.origin)), d = toObject_.vector(Vec3d(ray.direction));
    Boundary b[4];
    int n = q_.boundaries(o, d, b), code = int(hit.u);
    double t = hit.t, best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      double e = std::abs(double(float(b[i].t)) - double(hit.t));
      if (b[i].code == code && e < best) best = e, t = b[i].t;
    }
    return toSurfaceHit(hitAt(o, d, t, code), code);
  }

  const Solid* solid() const override { return closed() ? this : nullptr; }

  void crossings(const Vec3d& origin, const Vec3d& direction, double tMin, double tMax,
                 std::vector<Crossing>& out) const override {
    Vec3d o = toObject_.point(origin), d = toObject_.vector(direction);
    Boundary b[4];
    int n = q_.boundaries(o, d, b);
    if (!q_.capped() && n == 1) return;  // a tangent touch of the ellipsoid: not reported
    for (int i = 0; i < n; ++i) {
      if (!(b[i].t > tMin && b[i].t < tMax)) continue;
      HitInfo h = hitAt(o, d, b[i].t, b[i].code);
      Crossing c;
      c.t = b[i].t;
      c.entering = b[i].entering;
      c.normal = h.nWorld;
      c.primId = uint32_t(b[i].code);
      c.uv = h.uv;
      out.push_back(c);
    }
  }

  void solidBounds(Vec3d& lower, Vec3d& upper) const override {
    lower = worldLo_;
    upper = worldHi_;
  }

  SurfaceHit crossingHit(const Vec3d& origin, const Vec3d& direction, const Crossing& c) const override {
    return toSurfaceHit(hitAt(toObject_.point(origin), toObject_.vector(direction), c.t, int(c.primId)),
                        int(c.primId));
  }

  float area() const override {
    std::call_once(areaOnce_, [this] { area_ = estimateArea(); });
    return float(area_);
  }

  // Uniform by area, by the Crofton property of isotropic random lines (see estimateArea):
  // the crossings of such lines with the surface are uniformly distributed over it. A line
  // with k crossings is kept with probability k / kmax and one of its crossings picked; the
  // lines come from a splitmix stream seeded by (u, uPick), so the sample is a function of them.
  SurfaceSample sampleArea(Vec2f u, float uPick) const override {
    uint64_t s = (uint64_t(floatToBits(u.x)) << 32 | floatToBits(u.y)) ^
                 (uint64_t(floatToBits(uPick)) * 0x2545F4914F6CDD1Dull);
    int kmax = q_.capped() ? 4 : 2;
    HitInfo h{};
    h.pWorld = (worldLo_ + worldHi_) * 0.5;  // only if 1e5 lines all missed (a degenerate surface)
    h.nWorld = {0, 0, 1};
    for (int attempt = 0; attempt < 100000; ++attempt) {
      Vec3d o, d;
      randomLine(uniform01(s), uniform01(s), uniform01(s), uniform01(s), o, d);
      Boundary b[4];
      int n = q_.boundaries(o, d, b);
      int j = int(uniform01(s) * kmax);
      if (j < n) {
        h = hitAt(o, d, b[j].t, b[j].code);
        break;
      }
    }
    SurfaceSample out;
    out.p = Vec3f(h.pWorld);
    out.pError = Vec3f(h.errorWorld);
    out.n = Vec3f(h.nWorld);
    return out;
  }

  std::string describe() const override { return name_; }

 private:
  bool closed() const { return q_.capped() || (kind_ == Kind::Ellipsoid && !q_.clipped()); }

  static Vec3d faceNormal(int code) {
    Vec3d n(0.0);
    n[(code - 1) / 2] = (code - 1) % 2 ? 1 : -1;
    return n;
  }

  Vec3d normalAt(const Vec3d& p, int code) const {
    Vec3d n = code == 0 ? q_.form().gradient(p) : faceNormal(code);
    if (isBlack(n)) n = {0, 0, 1};  // the cone's apex: any direction (measure zero)
    return normalize(toWorld_.normal(n));
  }

  // The hit at ray parameter t on boundary `code`, in double. The quadric point is projected
  // onto F = 0 (quadric_math.h), then its distance to the surface is bounded from the
  // residual (distanceBound, object space) and carried to world space by the row norms of
  // the transform; cap points are set exactly on their face (no residual). The world point's
  // error adds the double transform's rounding (a few eps_double of |M p| + |T|, far below
  // float's) and the rounding to float, bounded by gamma(2) |p| (one rounding needs gamma(1);
  // the second ulp is margin).
  HitInfo hitAt(const Vec3d& o, const Vec3d& d, double t, int code) const {
    Vec3d p = o + d * t;
    double residual = 0;
    if (code == 0) {
      p = q_.project(p);
      residual = q_.distanceBound(p);
    } else {
      int axis = (code - 1) / 2;
      p[axis] = (code - 1) % 2 ? q_.upper()[axis] : q_.lower()[axis];
    }
    HitInfo h;
    h.pObject = p;
    h.pWorld = toWorld_.point(p);
    h.nWorld = normalAt(p, code);
    const auto& m = toWorld_.matrix();
    constexpr double epsD = std::numeric_limits<double>::epsilon();
    for (int i = 0; i < 3; ++i) {
      double mag = std::abs(m[4 * i] * p.x) + std::abs(m[4 * i + 1] * p.y) + std::abs(m[4 * i + 2] * p.z) +
                   std::abs(m[4 * i + 3]);
      h.errorWorld[i] = residual * rowNorm_[i] + 8 * epsD * mag + gamma(2) * std::abs(h.pWorld[i]);
    }
    h.uv = uvAt(p, code);
    return h;
  }

  SurfaceHit toSurfaceHit(const HitInfo& h, int code) const {
    SurfaceHit s;
    s.p = Vec3f(h.pWorld);
    s.pError = Vec3f(h.errorWorld);
    s.ng = Vec3f(h.nWorld);
    s.ns = s.ng;
    s.uv = h.uv;
    s.objectP = Vec3f(h.pObject);
    s.primId = 0;
    derivatives(h, code, s);
    return s;
  }

  // The gradients (object space) of uvAt's u and v at p on surface `code`, differentiated
  // from their definitions: phi = atan2(y/b, x/a) / 2 pi has gradient
  // (-Y / a, X / b, 0) / (2 pi (X^2 + Y^2)) with X = x/a, Y = y/b (zero on the axis, where it
  // is undefined); the ellipsoid's v = 1/2 + asin(z/c) / pi has dv/dz = 1 / (pi c sqrt(1 - (z/c)^2))
  // (zero at the poles, where it is infinite); a coordinate normalised to the bounds has
  // 1 / width along its axis. The clamp of uvAt to [0, 1] is ignored (it only acts at the
  // bounds).
  void uvGradients(const Vec3d& p, int code, Vec3d& gu, Vec3d& gv) const {
    const Vec3d &lo = q_.lower(), &hi = q_.upper();
    auto along = [&](int axis) {
      Vec3d g(0.0);
      double w = hi[axis] - lo[axis];
      if (w > 0) g[axis] = 1 / w;
      return g;
    };
    if (code != 0) {
      int axis = (code - 1) / 2;
      gu = along((axis + 1) % 3);
      gv = along((axis + 2) % 3);
      return;
    }
    if (kind_ == Kind::HyperbolicParaboloid || kind_ == Kind::General) {
      gu = along(0);
      gv = along(1);
      return;
    }
    Vec3d a = azimuthGradient(p.x / scales_.x, p.y / scales_.y);
    gu = {a.x / scales_.x, a.y / scales_.y, 0};
    if (kind_ == Kind::Ellipsoid) {
      double z = p.z / scales_.z, w = 1 - z * z;
      gv = Vec3d(0, 0, w > 0 ? 1 / (M_PI * scales_.z * std::sqrt(w)) : 0);
    } else {
      gv = along(2);
    }
  }

  // dpdu, dpdv (the tangents of uvAt's parameterisation, surface_derivatives.h, carried to
  // world space as vectors) and dndu, dndv: the world normal is m / |m| with m = N grad F
  // (N the inverse transpose), so along an object tangent t, dm = N H t with H the Hessian
  // [[2A, D, E], [D, 2B, F], [E, F, 2C]]. Where (u, v) is singular (the axis of the
  // azimuth, the ellipsoid's poles, a general quadric vertical to its x, y projection) the
  // tangents are an orthonormal frame of ng scaled by the world bounding box's diagonal.
  // Caps are planes (dndu = dndv = 0); so is the cone's apex, whose normal is fixed.
  void derivatives(const HitInfo& h, int code, SurfaceHit& s) const {
    const Vec3d& p = h.pObject;
    Vec3d g = code == 0 ? q_.form().gradient(p) : faceNormal(code);
    Vec3d gu, gv, du, dv;
    uvGradients(p, code, gu, gv);
    if (isBlack(g) || !tangentsFromUvGradients(g, gu, gv, du, dv)) {
      Vec3d wu, wv;
      tangentFrame(h.nWorld, length(worldHi_ - worldLo_), wu, wv);
      du = toObject_.vector(wu);
      dv = toObject_.vector(wv);
    }
    s.dpdu = Vec3f(toWorld_.vector(du));
    s.dpdv = Vec3f(toWorld_.vector(dv));
    if (code != 0 || isBlack(g)) return;
    const double* k = q_.form().k;
    auto hessian = [&](const Vec3d& t) {
      return Vec3d(2 * k[0] * t.x + k[3] * t.y + k[4] * t.z, k[3] * t.x + 2 * k[1] * t.y + k[5] * t.z,
                   k[4] * t.x + k[5] * t.y + 2 * k[2] * t.z);
    };
    Vec3d m = toWorld_.normal(g);
    s.dndu = Vec3f(unitVectorDerivative(m, toWorld_.normal(hessian(du))));
    s.dndv = Vec3f(unitVectorDerivative(m, toWorld_.normal(hessian(dv))));
  }

  Vec2f uvAt(const Vec3d& p, int code) const {
    const Vec3d &lo = q_.lower(), &hi = q_.upper();
    auto norm = [&](int axis) {
      double w = hi[axis] - lo[axis];
      return float(std::clamp(w > 0 ? (p[axis] - lo[axis]) / w : 0.5, 0.0, 1.0));
    };
    if (code != 0) {
      int axis = (code - 1) / 2;
      return {norm((axis + 1) % 3), norm((axis + 2) % 3)};
    }
    double phi = std::atan2(p.y / scales_.y, p.x / scales_.x) / (2 * M_PI);
    if (phi < 0) phi += 1;
    float u = float(phi) >= 1.0f ? 0.0f : float(phi);
    switch (kind_) {
      case Kind::Ellipsoid:
        return {u, float(0.5 + std::asin(std::clamp(p.z / scales_.z, -1.0, 1.0)) / M_PI)};
      case Kind::HyperbolicParaboloid:
      case Kind::General:
        return {norm(0), norm(1)};
      default:
        return {u, norm(2)};
    }
  }

  // An isotropic uniform random line through the world bounding sphere (centre C, radius
  // R): a uniform direction w and a uniform point of the disk of radius R across it. Returned
  // in object space, starting 2R before the disk.
  void randomLine(double u1, double u2, double u3, double u4, Vec3d& o, Vec3d& d) const {
    Vec3d c = (worldLo_ + worldHi_) * 0.5;
    double r = 0.5 * length(worldHi_ - worldLo_);
    double z = 1 - 2 * u1, sr = std::sqrt(std::max(0.0, 1 - z * z)), phi = 2 * M_PI * u2;
    Vec3d w{sr * std::cos(phi), sr * std::sin(phi), z};
    Vec3d a = std::abs(w.x) > 0.5 ? Vec3d(0, 1, 0) : Vec3d(1, 0, 0);
    Vec3d e1 = normalize(cross(w, a)), e2 = cross(w, e1);
    double rho = r * std::sqrt(u3), psi = 2 * M_PI * u4;
    Vec3d start = c + e1 * (rho * std::cos(psi)) + e2 * (rho * std::sin(psi)) - w * (2 * r);
    o = toObject_.point(start);
    d = toObject_.vector(w);
  }

  // The Cauchy-Crofton formula: for isotropic uniform lines meeting a ball of radius R, the
  // mean number of crossings with a surface inside it is 2 area / (4 pi R^2) (a sphere of
  // radius R is crossed exactly twice). Estimated with 2^16 lines from a Halton sequence
  // (bases 2, 3, 5, 7): measured within 0.1% of the analytic areas of spheres, cylinders
  // and capped cylinders (tests/cpp/test_quadrics.cpp, Quadric.Area).
  double estimateArea() const {
    const int n = 1 << 16;
    auto halton = [](int i, int base) {
      double f = 1, r = 0;
      for (; i > 0; i /= base) f /= base, r += f * (i % base);
      return r;
    };
    double crossings = 0;
    for (int i = 1; i <= n; ++i) {
      Vec3d o, d;
      randomLine(halton(i, 2), halton(i, 3), halton(i, 5), halton(i, 7), o, d);
      Boundary b[4];
      crossings += q_.boundaries(o, d, b);
    }
    double r = 0.5 * length(worldHi_ - worldLo_);
    return crossings / n * 2 * M_PI * r * r;
  }

  Kind kind_;
  ClippedQuadric q_;
  Vec3d scales_;
  Transform toWorld_, toObject_;
  Vec3d worldLo_, worldHi_;
  double rowNorm_[3] = {1, 1, 1};
  std::string name_;
  mutable std::once_flag areaOnce_;
  mutable double area_ = 0;
};

// A corner of "bounds", read in double (vec3 would round it to float).
Vec3d readCorner(const Params& box, const char* key) {
  std::vector<double> v = box.numbers(key);
  if (v.size() != 3) box.fail(key, "expected three numbers [x, y, z]");
  return {v[0], v[1], v[2]};
}

std::unique_ptr<Shape> makeQuadric(const Params& params, BuildContext&) {
  bool hasKind = params.has("kind"), hasCoefficients = params.has("coefficients");
  if (hasKind == hasCoefficients)
    params.fail(hasKind ? "coefficients" : "", "give exactly one of 'kind' and 'coefficients'");
  Kind kind = Kind::General;
  QuadricForm form;
  Vec3d s(1.0);
  std::string kindName = "general";
  if (hasKind) {
    kindName = params.choice("kind",
                             {"ellipsoid", "paraboloid", "hyperbolic_paraboloid", "hyperboloid1",
                              "hyperboloid2", "cone", "cylinder"},
                             "");
    static const std::pair<const char*, Kind> names[] = {
        {"ellipsoid", Kind::Ellipsoid},
        {"cylinder", Kind::Cylinder},
        {"cone", Kind::Cone},
        {"paraboloid", Kind::Paraboloid},
        {"hyperbolic_paraboloid", Kind::HyperbolicParaboloid},
        {"hyperboloid1", Kind::Hyperboloid1},
        {"hyperboloid2", Kind::Hyperboloid2}};
    for (const auto& [name, k] : names)
      if (kindName == name) kind = k;
    s.x = params.positive("a", 1.0);
    s.y = params.positive("b", 1.0);
    if (kind != Kind::Cylinder) s.z = params.positive("c", 1.0);
    double ia = 1 / (s.x * s.x), ib = 1 / (s.y * s.y), ic = 1 / (s.z * s.z);
    double* k = form.k;
    switch (kind) {
      case Kind::Ellipsoid:
        k[0] = ia, k[1] = ib, k[2] = ic, k[9] = -1;
        break;
      case Kind::Cylinder:
        k[0] = ia, k[1] = ib, k[9] = -1;
        break;
      case Kind::Cone:
        k[0] = ia, k[1] = ib, k[2] = -ic;
        break;
      case Kind::Paraboloid:
        k[0] = ia, k[1] = ib, k[8] = 1 / s.z;
        break;
      case Kind::HyperbolicParaboloid:
        k[0] = ia, k[1] = -ib, k[8] = 1 / s.z;
        break;
      case Kind::Hyperboloid1:
        k[0] = ia, k[1] = ib, k[2] = -ic, k[9] = -1;
        break;
      case Kind::Hyperboloid2:
        k[0] = ia, k[1] = ib, k[2] = -ic, k[9] = 1;
        break;
      case Kind::General:
        break;
    }
  } else {
    std::vector<double> c = params.numbers("coefficients");
    if (c.size() != 10)
      params.fail("coefficients", "expected 10 numbers A..J, got " + std::to_string(c.size()));
    bool quadratic = false;
    for (int i = 0; i < 10; ++i) form.k[i] = c[i], quadratic |= (i < 6 && c[i] != 0);
    if (!quadratic && c[6] == 0 && c[7] == 0 && c[8] == 0)
      params.fail("coefficients", "all of A..I are zero: that is not a surface");
  }
  Vec3d lo, hi;
  bool clipped = true;
  if (params.has("bounds")) {
    Params box = params.object("bounds");
    lo = readCorner(box, "min");
    hi = readCorner(box, "max");
    box.finish();
    if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
      params.fail("bounds", "expected max > min on every axis");
    if (kind == Kind::Ellipsoid && lo.x <= -s.x && lo.y <= -s.y && lo.z <= -s.z && hi.x >= s.x &&
        hi.y >= s.y && hi.z >= s.z) {
      lo = -s, hi = s, clipped = false;  // the box does not cut the ellipsoid
    }
  } else if (kind == Kind::Ellipsoid) {
    lo = -s, hi = s, clipped = false;
  } else {
    params.fail("bounds",
                "a " + kindName + " quadric is unbounded: give 'bounds' {\"min\": [..], \"max\": [..]}");
  }
  bool capped = params.boolean("capped", false);
  Transform toWorld = readTransform(params, "transform");
  std::string name = "quadric " + kindName + (capped ? " (capped)" : "");
  return std::make_unique<Quadric>(kind, ClippedQuadric(form, lo, hi, clipped, capped), s, toWorld, name);
}

}  // namespace

LANCER_REGISTER_TYPE(Shape, "quadric", makeQuadric);

}  // namespace lancer
