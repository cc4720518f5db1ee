#include "plugins/textures/projection.h"

#include <cmath>

#include "core/geometry/shape.h"
#include "core/params/params.h"

namespace lancer::textures {

namespace {

constexpr float kTwoPi = 6.283185307179586f;
constexpr float kInvPi = 0.3183098861837907f;
constexpr float kInvTwoPi = 0.15915494309189535f;

// Azimuth about +y from +x towards -z in [0,1), and its derivative along d (the
// sphere's convention: phi = atan2(-z, x)).
inline float azimuth(const Vec3f& p) {
  float phi = std::atan2(-p.z, p.x);
  if (phi < 0) phi += kTwoPi;
  float u = phi * kInvTwoPi;
  return u >= 1.0f ? 0.0f : u;
}
inline float azimuthDerivative(const Vec3f& p, const Vec3f& d) {
  float rho2 = p.x * p.x + p.z * p.z;
  return rho2 > 0 ? (p.z * d.x - p.x * d.z) / rho2 * kInvTwoPi : 0.0f;
}

// v = 1/2 + atan2(y, rho) / pi, rho = sqrt(x^2 + z^2): acos(-y / r) / pi, written so
// that its derivative has no 1/sqrt(1 - w^2) at the poles.
inline float polar(const Vec3f& p) {
  float rho = std::sqrt(p.x * p.x + p.z * p.z);
  return 0.5f + std::atan2(p.y, rho) * kInvPi;
}
inline float polarDerivative(const Vec3f& p, const Vec3f& d) {
  float rho = std::sqrt(p.x * p.x + p.z * p.z);
  float r2 = rho * rho + p.y * p.y;
  if (r2 == 0) return 0.0f;
  // At a pole the direction of rho is d's own horizontal part.
  float drho = rho > 0 ? (p.x * d.x + p.z * d.z) / rho : std::sqrt(d.x * d.x + d.z * d.z);
  return (rho * d.y - p.y * drho) / r2 * kInvPi;
}

// The face of a box projection: its (u,v) as  u = su * p[a] + ou,  v = sv * p[b] + ov.
struct Face {
  int a, b;
  float su, ou, sv, ov;
};

inline Face boxFace(const Vec3f& n) {
  float ax = std::abs(n.x), ay = std::abs(n.y), az = std::abs(n.z);
  if (ax >= ay && ax >= az && ax > 0) return n.x > 0 ? Face{2, 1, -1, 1, 1, 0} : Face{2, 1, 1, 0, 1, 0};
  if (ay >= az && ay > 0) return n.y > 0 ? Face{0, 2, 1, 0, -1, 1} : Face{0, 2, 1, 0, 1, 0};
  return n.z >= 0 ? Face{0, 1, 1, 0, 1, 0} : Face{0, 1, -1, 1, 1, 0};
}

}  // namespace

Projection Projection::read(const Params& params, const std::string& key) {
  Projection out;
  if (!params.has(key)) return out;
  Params m = params.object(key);
  std::string type = m.choice("type", {"uv", "planar", "spherical", "cylindrical", "box"}, "uv");
  if (type == "uv") {
    for (const char* k : {"transform", "space"})
      if (m.has(k)) m.fail(k, "applies to the projections (planar, spherical, cylindrical, box), not to uv");
    m.finish();
    return out;
  }
  out.kind_ = type == "planar"        ? Kind::Planar
              : type == "spherical"   ? Kind::Spherical
              : type == "cylindrical" ? Kind::Cylindrical
                                      : Kind::Box;
  out.world_ = m.choice("space", {"object", "world"}, "object") == "world";
  // The transform places the projection; points are projected in its own frame.
  Transform toMapping = readTransform(m, "transform").inverse();
  m.finish();
  const std::array<double, 16>& a = toMapping.matrix();
  for (int i = 0; i < 12; ++i) out.point_[i] = float(a[i]);
  for (int j = 0; j < 3; ++j) {
    Vec3d e(j == 0, j == 1, j == 2);
    Vec3d v = toMapping.vector(e), n = toMapping.normal(e);
    for (int i = 0; i < 3; ++i) {
      out.vector_.m[3 * i + j] = float(v[i]);
      out.normal_.m[3 * i + j] = float(n[i]);
    }
  }
  return out;
}

MappedUv Projection::map(const TextureQuery& q) const {
  MappedUv out;
  if (kind_ == Kind::Uv) {
    out.uv = q.uv;
    out.dudx = q.dudx;
    out.dvdx = q.dvdx;
    out.dudy = q.dudy;
    out.dvdy = q.dvdy;
    return out;
  }
  const Vec3f& p0 = world_ ? q.p : q.objectP;
  const float* m = point_;
  Vec3f p(m[0] * p0.x + m[1] * p0.y + m[2] * p0.z + m[3], m[4] * p0.x + m[5] * p0.y + m[6] * p0.z + m[7],
          m[8] * p0.x + m[9] * p0.y + m[10] * p0.z + m[11]);
  Vec3f dx = vector_(world_ ? q.dpdx : q.objectVector(q.dpdx));
  Vec3f dy = vector_(world_ ? q.dpdy : q.objectVector(q.dpdy));
  switch (kind_) {
    case Kind::Planar:
      out.uv = {p.x, p.y};
      out.dudx = dx.x, out.dvdx = dx.y, out.dudy = dy.x, out.dvdy = dy.y;
      break;
    case Kind::Spherical:
      out.uv = {azimuth(p), polar(p)};
      out.dudx = azimuthDerivative(p, dx), out.dudy = azimuthDerivative(p, dy);
      out.dvdx = polarDerivative(p, dx), out.dvdy = polarDerivative(p, dy);
      break;
    case Kind::Cylindrical:
      out.uv = {azimuth(p), p.y};
      out.dudx = azimuthDerivative(p, dx), out.dudy = azimuthDerivative(p, dy);
      out.dvdx = dx.y, out.dvdy = dy.y;
      break;
    case Kind::Box: {
      Face f = boxFace(normal_(world_ ? q.n : q.objectN));
      out.uv = {f.su * p[f.a] + f.ou, f.sv * p[f.b] + f.ov};
      out.dudx = f.su * dx[f.a], out.dvdx = f.sv * dx[f.b];
      out.dudy = f.su * dy[f.a], out.dvdy = f.sv * dy[f.b];
      break;
    }
    case Kind::Uv:
      break;
  }
  return out;
}

}  // namespace lancer::textures
