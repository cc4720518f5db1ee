// TriangleMesh: world-space triangles with optional per-vertex normals and (u,v).
// The one shape behind "mesh", "quad" and "box".
#pragma once
#include <vector>

#include "core/geometry/mesh_data.h"
#include "core/geometry/shape.h"

namespace lancer {

class TriangleMesh : public Shape {
 public:
  // Takes object-space data and places it by `toWorld`. Without normals, vertex
  // normals are the mean of the unit normals of the faces around each vertex
  // (the seed's N = sum N_i / m, section 3.2.3.3).
  TriangleMesh(MeshData data, const Transform& toWorld, std::string description);

  uint32_t attach(EmbreeScene& scene, uint32_t mask) override;
  SurfaceHit surfaceHit(const Ray& ray, const RayHit& hit) const override;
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

}  // namespace lancer
