#include "core/geometry/triangle_mesh.h"

#include <algorithm>
#include <cstring>

#include "core/error.h"
#include "core/geometry/surface_derivatives.h"
#include "core/math/float_error.h"

namespace lancer {

TriangleMesh::TriangleMesh(MeshData data, const Transform& toWorld, std::string description)
    : description_(std::move(description)) {
  objectPositions_ = std::move(data.positions);
  uvs_ = std::move(data.uvs);
  indices_ = std::move(data.indices);
  positions_.resize(objectPositions_.size());
  for (size_t i = 0; i < positions_.size(); ++i) positions_[i] = toWorld.point(objectPositions_[i]);
  // Placed as it is (identity transform, the common case for meshes read from files):
  // the object-space points are the world points bit for bit, so keep one copy.
  if (!positions_.empty() &&
      std::memcmp(positions_.data(), objectPositions_.data(), positions_.size() * sizeof(Vec3f)) == 0)
    objectPositions_ = {};
  // A mirroring transform would turn the right-hand-rule normals inwards: swap two
  // vertices of each triangle so that the emitting side stays the outside.
  if (toWorld.determinant() < 0)
    for (size_t t = 0; t + 2 < indices_.size(); t += 3) std::swap(indices_[t + 1], indices_[t + 2]);

  if (!data.normals.empty()) {
    normals_.resize(data.normals.size());
    for (size_t i = 0; i < normals_.size(); ++i) {
      Vec3f n = toWorld.normal(data.normals[i]);
      float len = length(n);
      normals_[i] = len > 0 ? n / len : Vec3f(0.f);
    }
  } else {
    normals_.assign(positions_.size(), Vec3f(0.f));
    for (size_t t = 0; t < triangleCount(); ++t) {
      Vec3f n = faceNormal(uint32_t(t));
      for (int k = 0; k < 3; ++k) normals_[indices_[3 * t + k]] += n;
    }
    for (Vec3f& n : normals_) {
      float len = length(n);
      n = len > 0 ? n / len : Vec3f(0.f);
    }
  }

  areaCdf_.resize(triangleCount());
  double sum = 0;
  for (size_t t = 0; t < triangleCount(); ++t) {
    const uint32_t* tri = triangle(uint32_t(t));
    Vec3d a(positions_[tri[0]]), b(positions_[tri[1]]), c(positions_[tri[2]]);
    sum += 0.5 * length(cross(b - a, c - a));
    areaCdf_[t] = float(sum);
  }
  totalArea_ = float(sum);
}

Vec3f TriangleMesh::faceNormal(uint32_t primId) const {
  const uint32_t* tri = triangle(primId);
  Vec3f n = cross(positions_[tri[1]] - positions_[tri[0]], positions_[tri[2]] - positions_[tri[0]]);
  float len = length(n);
  return len > 0 ? n / len : Vec3f(0.f);
}

Vec3f TriangleMesh::vertexError(uint32_t i) const {
  return abs(positions_[i]) * gamma(1);
}

uint32_t TriangleMesh::attach(EmbreeScene& scene, uint32_t mask) {
  return scene.addTriangles(positions_, indices_, mask);
}

void TriangleMesh::addDerivatives(const RayHit& hit, SurfaceHit& s) const {
  const uint32_t* tri = triangle(hit.primId);
  float b1 = hit.u, b2 = hit.v, b0 = 1 - b1 - b2;
  Vec3f ns = normals_[tri[0]] * b0 + normals_[tri[1]] * b1 + normals_[tri[2]] * b2;
  derivatives(hit.primId, ns, length(ns) > 0 && dot(ns, s.ng) < 0, s);
}

// The tangents of the triangle's (u, v) and the derivatives of the unit shading normal.
// With e1 = p1 - p0, e2 = p2 - p0 and the (u, v) differences d1 = uv1 - uv0, d2 = uv2 - uv0,
// [e1 e2] = [dpdu dpdv] [d1 d2], solved by the 2x2 inverse; without uvs (u, v) are the
// barycentrics (b1, b2), so dpdu = e1, dpdv = e2. A uv triangle of (nearly) zero area, whose
// |det| is at most 1e-6 |d1| |d2| (its uv angle under 1e-6 rad), gets an orthonormal
// frame of ng scaled by sqrt(2 area) instead. The shading normal is N / |N| with
// N = n0 b0 + n1 b1 + n2 b2 (times -1 when it was turned to ng's side), so along a tangent
// whose barycentric rates are (r1, r2), dN = (n1 - n0) r1 + (n2 - n0) r2 and
// dns = (dN - ns (ns . dN)) / |N|; the rates of dpdu and dpdv come from the same 2x2
// system (the Gram matrix of e1, e2). Flat triangles (equal vertex normals) get zero.
// All in double, rounded to float once at the end.
void TriangleMesh::derivatives(uint32_t primId, const Vec3f& interpolatedNormal, bool flipped,
                               SurfaceHit& s) const {
  const uint32_t* tri = triangle(primId);
  Vec3d p0(positions_[tri[0]]), e1 = Vec3d(positions_[tri[1]]) - p0, e2 = Vec3d(positions_[tri[2]]) - p0;
  Vec3d dpdu = e1, dpdv = e2;
  double areaTwice = length(cross(e1, e2));
  if (!(areaTwice > 0)) return;  // a degenerate triangle: no tangent plane
  if (!uvs_.empty()) {
    double u0 = uvs_[tri[0]].x, v0 = uvs_[tri[0]].y;
    double du1 = uvs_[tri[1]].x - u0, dv1 = uvs_[tri[1]].y - v0;
    double du2 = uvs_[tri[2]].x - u0, dv2 = uvs_[tri[2]].y - v0;
    double det = du1 * dv2 - dv1 * du2;
    double size = std::hypot(du1, dv1) * std::hypot(du2, dv2);
    if (std::abs(det) > 1e-6 * size && std::isfinite(det)) {
      dpdu = (e1 * dv2 - e2 * dv1) / det;
      dpdv = (e2 * du1 - e1 * du2) / det;
    } else {
      tangentFrame(Vec3d(s.ng), std::sqrt(areaTwice), dpdu, dpdv);
    }
  }
  s.dpdu = Vec3f(dpdu);
  s.dpdv = Vec3f(dpdv);

  Vec3d n0(normals_[tri[0]]), dn1 = Vec3d(normals_[tri[1]]) - n0, dn2 = Vec3d(normals_[tri[2]]) - n0;
  if (isBlack(dn1) && isBlack(dn2)) return;  // flat: dndu = dndv = 0
  Vec3d m(interpolatedNormal);
  if (!(length(m) > 0)) return;  // ns fell back to ng, which is constant
  // Barycentric rates (r1, r2) of a tangent t: [e1 e2] r = t, by the normal equations.
  double g11 = dot(e1, e1), g12 = dot(e1, e2), g22 = dot(e2, e2), gdet = g11 * g22 - g12 * g12;
  if (!(gdet > 0)) return;
  auto dns = [&](const Vec3d& t) {
    double a = dot(e1, t), b = dot(e2, t);
    double r1 = (g22 * a - g12 * b) / gdet, r2 = (g11 * b - g12 * a) / gdet;
    Vec3d d = unitVectorDerivative(m, dn1 * r1 + dn2 * r2);
    return flipped ? -d : d;
  };
  s.dndu = Vec3f(dns(dpdu));
  s.dndv = Vec3f(dns(dpdv));
}

SurfaceSample TriangleMesh::sampleArea(Vec2f u, float uPick) const {
  float target = uPick * totalArea_;
  size_t t = std::min<size_t>(std::upper_bound(areaCdf_.begin(), areaCdf_.end(), target) - areaCdf_.begin(),
                              triangleCount() - 1);
  // Uniform on the triangle (Turk's square-root mapping).
  float su = std::sqrt(u.x);
  float b1 = 1 - su, b2 = u.y * su, b0 = 1 - b1 - b2;
  const uint32_t* tri = triangle(uint32_t(t));
  const Vec3f &p0 = positions_[tri[0]], &p1 = positions_[tri[1]], &p2 = positions_[tri[2]];
  SurfaceSample s;
  s.p = p0 * b0 + p1 * b1 + p2 * b2;
  s.pError = (abs(p0 * b0) + abs(p1 * b1) + abs(p2 * b2)) * gamma(6);
  s.n = faceNormal(uint32_t(t));
  return s;
}

}  // namespace lancer
