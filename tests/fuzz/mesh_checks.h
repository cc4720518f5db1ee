// What a mesh reader promises (core/geometry/mesh_data.h), checked on every mesh a fuzz
// target reads: a violation is a bug even when nothing crashes, since the Embree scene
// and the shading code index with these values unchecked.
#pragma once
#include <cmath>
#include <string>

#include "core/geometry/mesh_data.h"
#include "tests/fuzz/fuzz_support.h"

namespace lancer::fuzz {

inline void checkMesh(const MeshData& mesh) {
  const size_t n = mesh.positions.size();
  if (mesh.indices.size() % 3 != 0) bug("indices are not whole triangles");
  for (uint32_t i : mesh.indices)
    if (i >= n) bug("index " + std::to_string(i) + " of " + std::to_string(n) + " positions");
  if (!mesh.normals.empty() && mesh.normals.size() != n) bug("normals are not one per position");
  if (!mesh.uvs.empty() && mesh.uvs.size() != n) bug("uvs are not one per position");
  for (const Vec3f& p : mesh.positions)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) bug("a non-finite position");
}

}  // namespace lancer::fuzz
