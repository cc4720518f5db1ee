// The core's triangle shapes: "mesh" (a file or inline arrays), "quad" and "box". Box and
// closed meshes also have a Solid view for CSG (mesh_solids.h).
#include "core/error.h"
#include "core/geometry/mesh_solids.h"
#include "core/geometry/triangle_mesh.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"

namespace lancer {

namespace {

void checkIndices(const Params& params, const MeshData& mesh) {
  for (size_t i = 0; i < mesh.indices.size(); ++i)
    if (mesh.indices[i] >= mesh.positions.size())
      params.fail("indices", "index " + std::to_string(mesh.indices[i]) + " at position " +
                                 std::to_string(i) + " is out of range (" +
                                 std::to_string(mesh.positions.size()) + " vertices)");
}

std::vector<Vec3f> readTriples(const Params& params, const std::string& key, size_t expectedCount) {
  std::vector<double> v = params.numbers(key);
  if (v.size() % 3 != 0) params.fail(key, "expected a flat list of x, y, z triples");
  if (expectedCount && v.size() / 3 != expectedCount)
    params.fail(key, "expected " + std::to_string(expectedCount) + " entries (one per vertex), got " +
                         std::to_string(v.size() / 3));
  std::vector<Vec3f> out(v.size() / 3);
  for (size_t i = 0; i < out.size(); ++i)
    out[i] = Vec3f(float(v[3 * i]), float(v[3 * i + 1]), float(v[3 * i + 2]));
  return out;
}

std::unique_ptr<Shape> makeMesh(const Params& params, BuildContext& context) {
  MeshData mesh;
  std::string description;
  if (params.has("file")) {
    if (params.has("vertices")) params.fail("vertices", "give either 'file' or inline 'vertices', not both");
    // A copy of the parsed file (kept by the AssetCache for the next scene naming it).
    mesh = *context.readAsset<MeshData>(
        params, "file", "mesh", "",
        [&](const auto& path) { return loadMeshFile(path.string(), params.string("file")); },
        [](const MeshData& m) { return vectorBytes(m.positions, m.normals, m.uvs, m.indices); });
    description = "mesh '" + params.string("file") + "'";
  } else {
    mesh.positions = readTriples(params, "vertices", 0);
    std::vector<double> idx = params.numbers("indices");
    if (idx.size() % 3 != 0 || idx.empty())
      params.fail("indices", "expected a non-empty flat list of triangle index triples");
    for (double d : idx) {
      if (d < 0 || d != std::floor(d)) params.fail("indices", "expected non-negative integers");
      mesh.indices.push_back(uint32_t(d));
    }
    checkIndices(params, mesh);
    if (params.has("normals")) mesh.normals = readTriples(params, "normals", mesh.positions.size());
    if (params.has("uvs")) {
      std::vector<double> uv = params.numbers("uvs");
      if (uv.size() != 2 * mesh.positions.size())
        params.fail("uvs", "expected " + std::to_string(mesh.positions.size()) + " (u, v) pairs");
      for (size_t i = 0; i < mesh.positions.size(); ++i)
        mesh.uvs.push_back({float(uv[2 * i]), float(uv[2 * i + 1])});
    }
    description = "inline mesh";
  }
  description += " (" + std::to_string(mesh.indices.size() / 3) + " triangles)";
  return makeMeshShape(std::move(mesh), readTransform(params, "transform"), description);
}

// Appends the parallelogram corner, +edgeU, +edgeU+edgeV, +edgeV with (u,v) along the edges.
void appendQuad(MeshData& mesh, const Vec3f& corner, const Vec3f& edgeU, const Vec3f& edgeV) {
  uint32_t base = uint32_t(mesh.positions.size());
  mesh.positions.insert(mesh.positions.end(),
                        {corner, corner + edgeU, corner + edgeU + edgeV, corner + edgeV});
  mesh.uvs.insert(mesh.uvs.end(), {{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  Vec3f n = normalize(cross(edgeU, edgeV));
  mesh.normals.insert(mesh.normals.end(), {n, n, n, n});
  mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

std::unique_ptr<Shape> makeQuad(const Params& params, BuildContext&) {
  Vec3f corner = params.vec3("corner"), edgeU = params.vec3("edge_u"), edgeV = params.vec3("edge_v");
  if (length(cross(edgeU, edgeV)) == 0) params.fail("edge_v", "edge_u and edge_v are parallel or zero");
  MeshData mesh;
  appendQuad(mesh, corner, edgeU, edgeV);
  return std::make_unique<TriangleMesh>(std::move(mesh), readTransform(params, "transform"), "quad");
}

std::unique_ptr<Shape> makeBox(const Params& params, BuildContext&) {
  Vec3f lo = params.vec3("min"), hi = params.vec3("max");
  if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
    params.fail("max", "expected max > min on every axis, got min " + describeJson(params.raw("min")) +
                           " and max " + describeJson(params.raw("max")));
  Vec3f s = hi - lo;
  Vec3f x{s.x, 0, 0}, y{0, s.y, 0}, z{0, 0, s.z};
  MeshData mesh;
  // Each face's edge_u x edge_v points outwards.
  appendQuad(mesh, {hi.x, lo.y, lo.z}, y, z);  // +x
  appendQuad(mesh, lo, z, y);                  // -x
  appendQuad(mesh, {lo.x, hi.y, lo.z}, z, x);  // +y
  appendQuad(mesh, lo, x, z);                  // -y
  appendQuad(mesh, {lo.x, lo.y, hi.z}, x, y);  // +z
  appendQuad(mesh, lo, y, x);                  // -z
  return makeBoxShape(std::move(mesh), Vec3d(lo), Vec3d(hi), readTransform(params, "transform"));
}

}  // namespace

LANCER_REGISTER_TYPE(Shape, "mesh", makeMesh);
LANCER_REGISTER_TYPE(Shape, "quad", makeQuad);
LANCER_REGISTER_TYPE(Shape, "box", makeBox);

}  // namespace lancer
