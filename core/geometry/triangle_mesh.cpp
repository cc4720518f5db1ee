#include "core/geometry/triangle_mesh.h"

#include <algorithm>
#include <cstring>

#include "core/error.h"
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

Vec3f TriangleMesh::vertexError(uint32_t i) const { return abs(positions_[i]) * gamma(1); }

uint32_t TriangleMesh::attach(EmbreeScene& scene, uint32_t mask) {
  return scene.addTriangles(positions_, indices_, mask);
}

SurfaceHit TriangleMesh::surfaceHit(const Ray&, const RayHit& hit) const {
  const uint32_t* tri = triangle(hit.primId);
  float b1 = hit.u, b2 = hit.v, b0 = 1 - b1 - b2;
  const Vec3f &p0 = positions_[tri[0]], &p1 = positions_[tri[1]], &p2 = positions_[tri[2]];
  SurfaceHit s;
  // The point from barycentrics lies on the triangle's plane up to the rounding of
  // this sum, whatever the error of (b1, b2) themselves: bound it (pbrt, 3.9.4).
  s.p = p0 * b0 + p1 * b1 + p2 * b2;
  s.pError = (abs(p0 * b0) + abs(p1 * b1) + abs(p2 * b2)) * gamma(7);
  s.ng = faceNormal(hit.primId);
  Vec3f ns = normals_[tri[0]] * b0 + normals_[tri[1]] * b1 + normals_[tri[2]] * b2;
  float len = length(ns);
  s.ns = len > 0 ? faceForward(ns / len, s.ng) : s.ng;
  if (!uvs_.empty()) {
    s.uv = uvs_[tri[0]] * b0 + uvs_[tri[1]] * b1 + uvs_[tri[2]] * b2;
  } else {
    s.uv = {b1, b2};
  }
  s.objectP = objectPositions_.empty()
                  ? s.p
                  : objectPositions_[tri[0]] * b0 + objectPositions_[tri[1]] * b1 + objectPositions_[tri[2]] * b2;
  s.primId = hit.primId;
  s.barycentric = {b1, b2};
  return s;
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
