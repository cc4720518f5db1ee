// Solid views of "box" and closed "mesh" (see mesh_solids.h): the boundary crossings that
// CSG combines. Everything is in double; only the rounding of the final point to float is
// left to pError.
#include "core/geometry/mesh_solids.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <mutex>
#include <unordered_map>

#include "core/geometry/solid.h"
#include "core/geometry/triangle_mesh.h"
#include "core/math/float_error.h"

namespace lancer {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDoubleEps = std::numeric_limits<double>::epsilon() * 0.5;

// Bound on the double rounding of toWorld.point(p): a few ulps of sum_j |M_ij| |p_j| + |M_i3|.
Vec3d transformError(const Transform& toWorld, const Vec3d& p) {
  const auto& m = toWorld.matrix();
  Vec3d e;
  for (int i = 0; i < 3; ++i)
    e[i] = 4 * kDoubleEps *
           (std::abs(m[4 * i]) * std::abs(p.x) + std::abs(m[4 * i + 1]) * std::abs(p.y) +
            std::abs(m[4 * i + 2]) * std::abs(p.z) + std::abs(m[4 * i + 3]));
  return e;
}

// ---------------------------------------------------------------------------------------
// box: Kajiya's slabs. In object space the box is the intersection of three slabs
// lo_i <= x_i <= hi_i. Along o + t d each slab is the t interval between
// (lo_i - o_i) / d_i and (hi_i - o_i) / d_i; the ray is inside the box on the intersection
// of the three intervals, [max of the near ends, min of the far ends]. An affine map keeps
// t, so the object-space t is the world-space t. A ray parallel to a slab (d_i = 0) is
// inside it when lo_i <= o_i <= hi_i (closed: a ray lying in a face counts as inside, the
// same for every box, so that equal faces of two boxes agree). An empty or zero-length
// interval (a miss, or a ray through an edge or corner) gives no crossings.
class BoxShape final : public TriangleMesh, public Solid {
 public:
  BoxShape(MeshData mesh, const Vec3d& lo, const Vec3d& hi, const Transform& toWorld)
      : TriangleMesh(std::move(mesh), toWorld, "box"),
        lo_(lo),
        hi_(hi),
        toWorld_(toWorld),
        toObject_(toWorld.inverse()) {
    for (int f = 0; f < 6; ++f) {
      Vec3d n(0.0);
      n[f / 2] = f % 2 == 0 ? 1 : -1;  // faces +x, -x, +y, -y, +z, -z, as makeBox lays them out
      normals_[f] = normalize(toWorld.normal(n));
    }
  }

  const Solid* solid() const override { return this; }

  void crossings(const Vec3d& origin, const Vec3d& direction, double tMin, double tMax,
                 std::vector<Crossing>& out) const override {
    Vec3d o = toObject_.point(origin), d = toObject_.vector(direction);
    double t0 = -kInf, t1 = kInf;
    int f0 = -1, f1 = -1;
    for (int i = 0; i < 3; ++i) {
      if (d[i] == 0) {
        if (o[i] < lo_[i] || o[i] > hi_[i]) return;
        continue;
      }
      double tn = (lo_[i] - o[i]) / d[i], tf = (hi_[i] - o[i]) / d[i];
      int fn = 2 * i + 1, ff = 2 * i;
      if (tn > tf) {
        std::swap(tn, tf);
        std::swap(fn, ff);
      }
      if (tn > t0) t0 = tn, f0 = fn;  // ties keep the lower axis: deterministic
      if (tf < t1) t1 = tf, f1 = ff;
    }
    if (!(t0 < t1)) return;
    if (f0 >= 0 && t0 > tMin && t0 < tMax) out.push_back(crossing(o, d, t0, f0, true));
    if (f1 >= 0 && t1 > tMin && t1 < tMax) out.push_back(crossing(o, d, t1, f1, false));
  }

  void solidBounds(Vec3d& lower, Vec3d& upper) const override {
    lower = Vec3d(kInf);
    upper = Vec3d(-kInf);
    for (int c = 0; c < 8; ++c) {
      Vec3d p = toWorld_.point(Vec3d(c & 1 ? hi_.x : lo_.x, c & 2 ? hi_.y : lo_.y, c & 4 ? hi_.z : lo_.z));
      lower = min(lower, p);
      upper = max(upper, p);
    }
  }

  SurfaceHit crossingHit(const Vec3d& origin, const Vec3d& direction, const Crossing& c) const override {
    int face = int(c.primId / 2);
    Vec3d p = onFace(toObject_.point(origin) + toObject_.vector(direction) * c.t, face);
    Vec3d world = toWorld_.point(p);
    SurfaceHit s;
    s.p = Vec3f(world);
    s.pError = abs(s.p) * gamma(2) + Vec3f(transformError(toWorld_, p));
    s.ng = s.ns = Vec3f(normals_[face]);
    Vec2f uv = faceUv(face, p);
    s.uv = uv;
    // The face's (u, v) run along two box axes over the box's extent (faceUv); the normal
    // is constant on a face, so dndu = dndv = 0.
    int au = faceUAxis(face), av = 3 - face / 2 - au;
    Vec3d du(0.0), dv(0.0);
    du[au] = hi_[au] - lo_[au];
    dv[av] = hi_[av] - lo_[av];
    s.dpdu = Vec3f(toWorld_.vector(du));
    s.dpdv = Vec3f(toWorld_.vector(dv));
    s.objectP = Vec3f(p);
    s.primId = c.primId;
    // Barycentrics on the face's two triangles (corner, +U, +U+V) and (corner, +U+V, +V).
    s.barycentric = c.primId % 2 == 0 ? Vec2f(uv.x - uv.y, uv.y) : Vec2f(uv.x, uv.y - uv.x);
    return s;
  }

 private:
  // The point moved exactly onto its face's plane and clamped into the face.
  Vec3d onFace(Vec3d p, int face) const {
    for (int i = 0; i < 3; ++i) p[i] = std::clamp(p[i], lo_[i], hi_[i]);
    p[face / 2] = face % 2 == 0 ? hi_[face / 2] : lo_[face / 2];
    return p;
  }

  // The axis along which faceUv's u runs on `face` (v runs along the remaining one).
  static int faceUAxis(int face) {
    static const int axis[6] = {1, 2, 2, 0, 0, 1};
    return axis[face];
  }

  // (u, v) of makeBox's quads: along each face's edge_u and edge_v, in [0, 1].
  Vec2f faceUv(int face, const Vec3d& p) const {
    Vec3d r = (p - lo_) / (hi_ - lo_);
    switch (face) {
      case 0:
        return {float(r.y), float(r.z)};
      case 1:
        return {float(r.z), float(r.y)};
      case 2:
        return {float(r.z), float(r.x)};
      case 3:
        return {float(r.x), float(r.z)};
      case 4:
        return {float(r.x), float(r.y)};
      default:
        return {float(r.y), float(r.x)};
    }
  }

  Crossing crossing(const Vec3d& o, const Vec3d& d, double t, int face, bool entering) const {
    Crossing c;
    c.t = t;
    c.entering = entering;
    c.normal = normals_[face];
    c.uv = faceUv(face, onFace(o + d * t, face));
    c.primId = uint32_t(2 * face + (c.uv.x >= c.uv.y ? 0 : 1));
    return c;
  }

  Vec3d lo_, hi_;
  Transform toWorld_, toObject_;
  Vec3d normals_[6];
};

// ---------------------------------------------------------------------------------------
// Closed mesh. Every triangle is tested in double against its world-space float vertices
// (the very triangles Embree renders) with the watertight test of Woop, Benthin and Wald
// (JCGT 2013): the ray is sheared onto +z, and the three 2D edge functions of the sheared
// triangle decide inclusion. An edge shared by two triangles gets the same edge function
// with opposite sign in both, so no ray slips between them; a ray exactly through an
// edge or vertex may hit several triangles at (nearly) the same t, and those hits are
// merged by the sum of their signs (+1 entering when d . n < 0, n by the right-hand rule,
// outward for a closed mesh). Cost: linear in the triangle count, after a bounding-box test.
class MeshShape final : public TriangleMesh, public Solid {
 public:
  MeshShape(MeshData mesh, const Transform& toWorld, std::string description)
      : TriangleMesh(std::move(mesh), toWorld, std::move(description)) {}

  const Solid* solid() const override {
    std::call_once(once_, [this] { checkClosed(); });
    return closed_ ? this : nullptr;
  }

  void crossings(const Vec3d& origin, const Vec3d& direction, double tMin, double tMax,
                 std::vector<Crossing>& out) const override {
    if (!hitsBounds(origin, direction, tMin, tMax)) return;
    Shear s(direction);
    struct Hit {
      double t;
      int sign;
      uint32_t prim;
    };
    thread_local std::vector<Hit> hits;
    hits.clear();
    for (uint32_t prim : triangles_) {
      double b1, b2, t;
      if (!shearedTest(s, origin, prim, b1, b2, t) || !(t > tMin && t < tMax)) continue;
      const uint32_t* tri = triangle(prim);
      Vec3d p0(position(tri[0])), p1(position(tri[1])), p2(position(tri[2]));
      double dn = dot(direction, cross(p1 - p0, p2 - p0));
      if (dn != 0) hits.push_back({t, dn < 0 ? 1 : -1, prim});
    }
    std::sort(hits.begin(), hits.end(),
              [](const Hit& a, const Hit& b) { return a.t < b.t || (a.t == b.t && a.prim < b.prim); });
    double scale = maxComponent(abs(origin)) / maxComponent(abs(direction));
    bool inside = false, first = true;
    for (size_t i = 0; i < hits.size();) {
      // Hits within a few ulps of each other are one crossing (an edge or a vertex).
      size_t j = i;
      int sum = 0;
      double tol = 64 * kDoubleEps * (std::abs(hits[i].t) + scale);
      while (j < hits.size() && hits[j].t - hits[i].t <= tol) sum += hits[j++].sign;
      if (sum != 0) {
        bool entering = sum > 0;
        if (first) inside = !entering, first = false;
        if (entering != inside) {  // keep the list alternating
          out.push_back(makeCrossing(origin, direction, hits[i].t, hits[i].prim, entering));
          inside = entering;
        }
      }
      i = j;
    }
  }

  void solidBounds(Vec3d& lower, Vec3d& upper) const override {
    lower = lo_;
    upper = hi_;
  }

  SurfaceHit crossingHit(const Vec3d& origin, const Vec3d& direction, const Crossing& c) const override {
    return hitOn(origin, direction, c.t, c.primId);
  }

 private:
  struct Shear {
    int kx, ky, kz;
    double sx, sy, sz;
    explicit Shear(const Vec3d& d) {
      Vec3d a = abs(d);
      kz = a.x > a.y ? (a.x > a.z ? 0 : 2) : (a.y > a.z ? 1 : 2);
      kx = (kz + 1) % 3;
      ky = (kx + 1) % 3;
      if (d[kz] < 0) std::swap(kx, ky);  // keep the winding of the sheared triangle
      sx = d[kx] / d[kz];
      sy = d[ky] / d[kz];
      sz = 1 / d[kz];
    }
  };

  bool shearedTest(const Shear& s, const Vec3d& o, uint32_t prim, double& b1, double& b2, double& t) const {
    const uint32_t* tri = triangle(prim);
    Vec3d a = Vec3d(position(tri[0])) - o, b = Vec3d(position(tri[1])) - o, c = Vec3d(position(tri[2])) - o;
    double ax = a[s.kx] - s.sx * a[s.kz], ay = a[s.ky] - s.sy * a[s.kz];
    double bx = b[s.kx] - s.sx * b[s.kz], by = b[s.ky] - s.sy * b[s.kz];
    double cx = c[s.kx] - s.sx * c[s.kz], cy = c[s.ky] - s.sy * c[s.kz];
    double u = cx * by - cy * bx, v = ax * cy - ay * cx, w = bx * ay - by * ax;
    if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return false;
    double det = u + v + w;
    if (det == 0) return false;
    t = (u * s.sz * a[s.kz] + v * s.sz * b[s.kz] + w * s.sz * c[s.kz]) / det;
    b1 = v / det;
    b2 = w / det;
    return std::isfinite(t);
  }

  SurfaceHit hitOn(const Vec3d& origin, const Vec3d& direction, double t, uint32_t prim) const {
    double b1 = 1.0 / 3, b2 = 1.0 / 3, tt;
    shearedTest(Shear(direction), origin, prim, b1, b2, tt);
    RayHit rh;
    rh.t = float(t);
    rh.primId = prim;
    rh.u = float(std::clamp(b1, 0.0, 1.0));
    rh.v = float(std::clamp(b2, 0.0, 1.0 - double(rh.u)));
    return surfaceHit(Ray(), rh);
  }

  Crossing makeCrossing(const Vec3d& o, const Vec3d& d, double t, uint32_t prim, bool entering) const {
    Crossing c;
    c.t = t;
    c.entering = entering;
    c.normal = normalize(Vec3d(faceNormal(prim)));
    c.primId = prim;
    c.uv = hitOn(o, d, t, prim).uv;
    return c;
  }

  bool hitsBounds(const Vec3d& o, const Vec3d& d, double tMin, double tMax) const {
    for (int i = 0; i < 3; ++i) {
      if (d[i] == 0) {
        if (o[i] < lo_[i] || o[i] > hi_[i]) return false;
        continue;
      }
      double tn = (lo_[i] - o[i]) / d[i], tf = (hi_[i] - o[i]) / d[i];
      if (tn > tf) std::swap(tn, tf);
      // Widened by a relative 1e-9: the triangle tests decide, the box only culls.
      double pad = 1e-9 * (std::abs(tn) + std::abs(tf)) + 1e-300;
      tMin = std::max(tMin, tn - pad);
      tMax = std::min(tMax, tf + pad);
      if (tMin > tMax) return false;
    }
    return true;
  }

  // Closed: after welding equal positions, every directed edge a->b of a non-degenerate
  // triangle occurs exactly once and its reverse b->a exactly once (a closed, consistently
  // oriented 2-manifold).
  void checkClosed() const {
    std::unordered_map<uint64_t, uint32_t> weld;
    std::vector<uint32_t> id(triangleCount() * 3);
    auto key = [](const Vec3f& p) {
      float c[3] = {p.x + 0.0f, p.y + 0.0f, p.z + 0.0f};  // -0 and +0 weld together
      uint32_t u[3];
      std::memcpy(u, c, sizeof u);
      return (uint64_t(u[0]) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(u[1]) * 0xC2B2AE3D27D4EB4Full) ^ u[2];
    };
    std::unordered_map<uint64_t, std::vector<std::pair<Vec3f, uint32_t>>> buckets;
    uint32_t next = 0;
    for (size_t k = 0; k < id.size(); ++k) {
      const Vec3f& p = position(triangle(uint32_t(k / 3))[k % 3]);
      auto& bucket = buckets[key(p)];
      auto it = std::find_if(bucket.begin(), bucket.end(), [&](const auto& e) { return e.first == p; });
      if (it == bucket.end())
        bucket.push_back({p, id[k] = next++});
      else
        id[k] = it->second;
    }
    std::unordered_map<uint64_t, int> edges;
    lo_ = Vec3d(kInf);
    hi_ = Vec3d(-kInf);
    for (uint32_t t = 0; t < triangleCount(); ++t) {
      uint32_t a = id[3 * t], b = id[3 * t + 1], c = id[3 * t + 2];
      if (a == b || b == c || c == a) continue;
      triangles_.push_back(t);
      for (auto [x, y] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}})
        ++edges[(uint64_t(x) << 32) | y];
      for (int k = 0; k < 3; ++k) {
        lo_ = min(lo_, Vec3d(position(triangle(t)[k])));
        hi_ = max(hi_, Vec3d(position(triangle(t)[k])));
      }
    }
    closed_ = !triangles_.empty();
    for (auto [e, count] : edges) {
      auto reverse = edges.find((e << 32) | (e >> 32));
      if (count != 1 || reverse == edges.end() || reverse->second != 1) closed_ = false;
    }
  }

  mutable std::once_flag once_;
  mutable bool closed_ = false;
  mutable std::vector<uint32_t> triangles_;  // the non-degenerate ones
  mutable Vec3d lo_, hi_;
};

}  // namespace

std::unique_ptr<Shape> makeBoxShape(MeshData mesh, const Vec3d& lo, const Vec3d& hi,
                                    const Transform& toWorld) {
  return std::make_unique<BoxShape>(std::move(mesh), lo, hi, toWorld);
}

std::unique_ptr<Shape> makeMeshShape(MeshData mesh, const Transform& toWorld, std::string description) {
  return std::make_unique<MeshShape>(std::move(mesh), toWorld, std::move(description));
}

}  // namespace lancer
