// TriangleMesh: world-space triangles with optional per-vertex normals and (u,v).
// The one shape behind "mesh", "quad" and "box".
#pragma once
#include <vector>

#include "core/geometry/mesh_data.h"
#include "core/geometry/shape.h"
#include "core/math/float_error.h"
#include "core/math/packed3.h"

namespace lancer {

class TriangleMesh : public Shape {
 public:
  // Takes object-space data and places it by `toWorld`. Without normals, vertex
  // normals are the mean of the unit normals of the faces around each vertex
  // (the seed's N = sum N_i / m, section 3.2.3.3).
  TriangleMesh(MeshData data, const Transform& toWorld, std::string description);

  uint32_t attach(EmbreeScene& scene, uint32_t mask) override;
  // Final and inline (below): shading calls it without the virtual dispatch, and what a
  // caller does not read of the hit is then not computed.
  SurfaceHit surfaceHit(const Ray& ray, const RayHit& hit) const final;
  void addDerivatives(const RayHit& hit, SurfaceHit& s) const override;
  float area() const override { return totalArea_; }
  SurfaceSample sampleArea(Vec2f u, float uPick) const override;
  const TriangleMesh* triangleMesh() const override { return this; }
  std::string describe() const override { return description_; }

  size_t triangleCount() const { return indices_.size() / 3; }
  const uint32_t* triangle(uint32_t primId) const { return &indices_[3 * primId]; }
  const Vec3f& position(uint32_t i) const { return positions_[i]; }
  const Vec3f& normal(uint32_t i) const { return normals_[i]; }
  Vec3f faceNormal(uint32_t primId) const;
  // Bound on the rounding error of a stored vertex (for rays spawned at vertices).
  Vec3f vertexError(uint32_t i) const;

 private:
  // Fills s.dpdu, s.dpdv, s.dndu, s.dndv for triangle primId (see triangle_mesh.cpp);
  // interpolatedNormal is the unnormalised interpolated vertex normal, flipped whether ns
  // was turned to ng's side.
  void derivatives(uint32_t primId, const Vec3f& interpolatedNormal, bool flipped, SurfaceHit& s) const;

  std::vector<Vec3f> positions_, normals_, objectPositions_;
  std::vector<Vec2f> uvs_;
  std::vector<uint32_t> indices_;
  std::vector<float> areaCdf_;  // cumulative triangle areas, for sampling
  float totalArea_ = 0;
  std::string description_;
};

// The point, its error bound, the face normal and the interpolated shading normal, on
// packed registers (this runs for every camera ray that hits a mesh): each lane computes
// what the Vec3f expression in the comment above it would, bit for bit.
inline SurfaceHit TriangleMesh::surfaceHit(const Ray&, const RayHit& hit) const {
  const uint32_t* tri = triangle(hit.primId);
  float b1 = hit.u, b2 = hit.v, b0 = 1 - b1 - b2;
  Packed3 p0 = pack(positions_[tri[0]]), p1 = pack(positions_[tri[1]]), p2 = pack(positions_[tri[2]]);
  Packed3 w0 = p0 * splat(b0), w1 = p1 * splat(b1), w2 = p2 * splat(b2);
  // p = p0 b0 + p1 b1 + p2 b2. The point from barycentrics lies on the triangle's plane up
  // to the rounding of this sum, whatever the error of (b1, b2) themselves: bound it
  // (pbrt, 3.9.4), pError = (|p0 b0| + |p1 b1| + |p2 b2|) gamma(7).
  Vec3f p = unpack(w0 + w1 + w2);
  Vec3f pError = unpack((abs(w0) + abs(w1) + abs(w2)) * splat(gamma(7)));
  // ng = faceNormal(hit.primId)
  Packed3 ng = normalizeOrZero(cross(p1 - p0, p2 - p0));
  // ns = the interpolated vertex normal, unit, faced to ng's side; ng where it vanishes.
  Packed3 n = pack(normals_[tri[0]]) * splat(b0) + pack(normals_[tri[1]]) * splat(b1) +
              pack(normals_[tri[2]]) * splat(b2);
  float len = std::sqrt(dot(n, n));
  Packed3 ns = ng;
  if (len > 0) {
    ns = n / splat(len);
    if (dot(ns, ng) < 0) ns = -ns;
  }
  Vec2f uv = uvs_.empty() ? Vec2f(b1, b2) : uvs_[tri[0]] * b0 + uvs_[tri[1]] * b1 + uvs_[tri[2]] * b2;
  Vec3f objectP = objectPositions_.empty() ? p
                                           : objectPositions_[tri[0]] * b0 + objectPositions_[tri[1]] * b1 +
                                                 objectPositions_[tri[2]] * b2;
  // Built whole, each field written once (a record cleared first and then filled would
  // be written twice); the derivatives stay zero until addDerivatives.
  return SurfaceHit{p, pError, unpack(ng), unpack(ns), uv, objectP, {}, {}, {}, {}, hit.primId, {b1, b2}};
}

}  // namespace lancer
