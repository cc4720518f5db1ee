// "subdiv": a Catmull-Clark subdivision surface, refined with OpenSubdiv into the core's
// TriangleMesh (so it renders, samples and Gouraud-shades like any mesh).
//
//   {"type": "subdiv", "vertices": [[-1,-1,-1], ...], "faces": [[0,1,3,2], ...],
//    "creases": [[0, 1, 10], ...], "mode": "adaptive", "tessellation_rate": 8}
//
// Parameters
//   vertices           the control points: a list of [x, y, z] (or a flat list of x, y, z).
//   faces              a list of faces, each a list of 3 or more vertex indices (zero-based),
//                      counter-clockwise seen from outside; quads and any n-gons.
//   file               instead of vertices/faces: an OBJ file read polygon by polygon (only
//                      `v` and `f` lines; the core mesh reader would triangulate, which changes
//                      a Catmull-Clark surface). Indices in `creases` are then zero-based
//                      indices into the file's `v` lines.
//   creases            optional list of [v0, v1, sharpness]: the edge v0-v1 (it must be an edge
//                      of a face) gets Sdc crease sharpness (0 smooth; each unit keeps the edge
//                      sharp for one more level of refinement; 10 or more, or "infinite", is
//                      infinitely sharp: the limit surface keeps a crease along the edge).
//   boundary           "edge_and_corner" (default: boundary edges and corners are interpolated)
//                      or "edge_only" (boundary edges interpolated, corners smoothed).
//   mode               "adaptive" (default) or "uniform".
//   level              uniform: refinement level 0..8 (default 3): Far::TopologyRefiner
//                      uniform refinement, the vertices refined by Far::PrimvarRefiner; each
//                      level multiplies the face count by 4 (all faces are quads from level 1).
//   limit              uniform: true (default) projects the last level's vertices to their
//                      limit positions with limit normals; false keeps the refined control
//                      points (the surface then lies slightly off the limit).
//   tessellation_rate  adaptive: segments on an edge of the mean control-edge length
//                      (default 8). Every control edge gets its own rate from its length,
//                      round(rate * length / mean length), clamped to [1, max_edge_rate]; both
//                      faces of an edge use that one rate and share its points, so the mesh is
//                      watertight. Each face is tessellated on the limit surface by
//                      Bfr::Tessellation, the points evaluated by Bfr::Surface.
//   max_edge_rate      adaptive: upper bound of an edge's rate (default 64).
//   transform          placement (any affine transform; applied to the refined mesh).
#include <cmath>

#include "core/error.h"
#include "core/geometry/triangle_mesh.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "plugins/subdiv/subdiv_mesh.h"

namespace lancer {

namespace {

using subdiv::ControlMesh;

int indexValue(const Params& params, const std::string& key, const Json& v, size_t vertexCount) {
  if (!v.is_number_integer() || v.get<long long>() < 0)
    params.fail(key, "expected a vertex index (a non-negative integer), got " + describeJson(v));
  long long i = v.get<long long>();
  if (size_t(i) >= vertexCount)
    params.fail(key, "vertex index " + std::to_string(i) + " is out of range (" +
                         std::to_string(vertexCount) + " vertices)");
  return int(i);
}

void readInline(const Params& params, ControlMesh& mesh) {
  const Json& v = params.raw("vertices");
  if (!v.is_array() || v.empty())
    params.fail("vertices", "expected a non-empty list of [x, y, z], got " + describeJson(v));
  if (v[0].is_number()) {
    std::vector<double> flat = params.numbers("vertices");
    if (flat.size() % 3) params.fail("vertices", "expected a flat list of x, y, z triples");
    for (size_t i = 0; i < flat.size(); i += 3) mesh.vertices.push_back({flat[i], flat[i + 1], flat[i + 2]});
  } else {
    for (size_t i = 0; i < v.size(); ++i) {
      bool ok = v[i].is_array() && v[i].size() == 3;
      for (size_t c = 0; ok && c < 3; ++c) ok = v[i][c].is_number() && std::isfinite(v[i][c].get<double>());
      if (!ok)
        params.fail("vertices[" + std::to_string(i) + "]",
                    "expected [x, y, z] (finite numbers), got " + describeJson(v[i]));
      mesh.vertices.push_back({v[i][0].get<double>(), v[i][1].get<double>(), v[i][2].get<double>()});
    }
  }
  const Json& faces = params.raw("faces");
  if (!faces.is_array() || faces.empty())
    params.fail("faces", "expected a non-empty list of faces, got " + describeJson(faces));
  for (size_t f = 0; f < faces.size(); ++f) {
    std::string key = "faces[" + std::to_string(f) + "]";
    if (!faces[f].is_array() || faces[f].size() < 3)
      params.fail(key, "expected a list of 3 or more vertex indices, got " + describeJson(faces[f]));
    size_t first = mesh.faceIndices.size();
    for (size_t k = 0; k < faces[f].size(); ++k) {
      int i = indexValue(params, key + "[" + std::to_string(k) + "]", faces[f][k], mesh.vertices.size());
      for (size_t j = first; j < mesh.faceIndices.size(); ++j)
        if (mesh.faceIndices[j] == i)
          params.fail(key, "the face uses vertex " + std::to_string(i) + " twice");
      mesh.faceIndices.push_back(i);
    }
    mesh.faceSizes.push_back(int(faces[f].size()));
  }
}

void readCreases(const Params& params, ControlMesh& mesh) {
  if (!params.has("creases")) return;
  const Json& list = params.raw("creases");
  if (!list.is_array())
    params.fail("creases", "expected a list of [v0, v1, sharpness], got " + describeJson(list));
  for (size_t c = 0; c < list.size(); ++c) {
    std::string key = "creases[" + std::to_string(c) + "]";
    const Json& e = list[c];
    if (!e.is_array() || e.size() != 3)
      params.fail(key, "expected [v0, v1, sharpness], got " + describeJson(e));
    subdiv::Crease crease;
    crease.v0 = indexValue(params, key + "[0]", e[0], mesh.vertices.size());
    crease.v1 = indexValue(params, key + "[1]", e[1], mesh.vertices.size());
    if (e[2].is_string() && e[2].get<std::string>() == "infinite") {
      crease.sharpness = 10.0f;
    } else if (e[2].is_number() && std::isfinite(e[2].get<double>()) && e[2].get<double>() >= 0) {
      crease.sharpness = float(std::min(e[2].get<double>(), 10.0));
    } else {
      params.fail(key + "[2]", "expected a sharpness >= 0 or \"infinite\", got " + describeJson(e[2]));
    }
    if (!subdiv::hasEdge(mesh, crease.v0, crease.v1))
      params.fail(key, "vertices " + std::to_string(crease.v0) + " and " + std::to_string(crease.v1) +
                           " are not joined by an edge of a face");
    mesh.creases.push_back(crease);
  }
}

std::unique_ptr<Shape> makeSubdiv(const Params& params, BuildContext& context) {
  ControlMesh mesh;
  std::string source;
  if (params.has("file")) {
    for (const char* key : {"vertices", "faces"})
      if (params.has(key)) params.fail(key, "give either 'file' or inline 'vertices' and 'faces', not both");
    mesh = *context.readAsset<ControlMesh>(
        params, "file", "control mesh", "",
        [&](const auto& path) { return subdiv::readPolygonObj(path.string(), params.string("file")); },
        [](const ControlMesh& m) { return vectorBytes(m.vertices, m.faceSizes, m.faceIndices, m.creases); });
    source = "'" + params.string("file") + "'";
  } else {
    readInline(params, mesh);
    source = "inline";
  }
  readCreases(params, mesh);
  mesh.sharpCorners =
      params.choice("boundary", {"edge_and_corner", "edge_only"}, "edge_and_corner") == "edge_and_corner";
  std::string mode = params.choice("mode", {"adaptive", "uniform"}, "adaptive");
  auto only = [&](const char* key, const char* wanted) {
    if (params.has(key) && mode != wanted)
      params.fail(key, std::string("applies to mode '") + wanted + "' only");
  };
  only("level", "uniform");
  only("limit", "uniform");
  only("tessellation_rate", "adaptive");
  only("max_edge_rate", "adaptive");

  MeshData data;
  subdiv::Stats stats;
  std::string what;
  try {
    if (mode == "uniform") {
      int level = params.integer("level", 3, 0);
      if (level > 8) params.fail("level", "expected at most 8, got " + std::to_string(level));
      bool limit = params.boolean("limit", true);
      // Each level makes every face four (an n-gon n quads at the first level): the
      // refined quads, about as many vertices, two triangles each. OpenSubdiv keeps every
      // level's topology (about 160 bytes a last-level quad with the levels before it) and
      // the refinement works on double points (five arrays of 24 bytes a vertex).
      uint64_t quads = 0;
      for (int n : mesh.faceSizes) quads += uint64_t(level == 0 ? 1 : n);
      for (int l = 1; l < level; ++l) quads = saturatingMul(quads, 4);
      uint64_t triangles = level == 0 ? uint64_t(mesh.faceIndices.size() - 2 * mesh.faceSizes.size())
                                      : saturatingMul(quads, 2);
      context.reserveMemory(
          params, "level",
          saturatingAdd(triangleMeshBytes(quads, triangles), saturatingMul(quads, 160 + 5 * 24)),
          "subdivision level " + std::to_string(level) + " (" + std::to_string(quads) + " quads)");
      data = subdiv::refineUniform(mesh, level, limit, &stats);
      what = "uniform level " + std::to_string(level) + (limit ? " at the limit" : "") + ", " +
             std::to_string(stats.vertices) + " vertices, " + std::to_string(stats.faces) + " faces";
    } else {
      double rate = params.positive("tessellation_rate", 8.0);
      int maxRate = params.integer("max_edge_rate", 64, 1);
      // The Bfr evaluation keeps a position and two derivatives in double (72 bytes) a point.
      data =
          subdiv::tessellateAdaptive(mesh, rate, maxRate, &stats, [&](uint64_t vertices, uint64_t triangles) {
            context.reserveMemory(
                params, "",
                saturatingAdd(triangleMeshBytes(vertices, triangles), saturatingMul(vertices, 72)),
                "the adaptive tessellation (up to " + std::to_string(triangles) + " triangles)");
          });
      what = "adaptive, edge rates " + std::to_string(stats.minRate) + ".." + std::to_string(stats.maxRate) +
             ", " + std::to_string(stats.vertices) + " vertices";
    }
  } catch (const Error& e) {
    // OpenSubdiv's topology messages name no file: prefix the object's path.
    std::string m = e.what();
    if (m.rfind("OpenSubdiv", 0) == 0) params.fail("", m);
    throw;
  }
  std::string description =
      "subdiv " + source + " (" + what + ", " + std::to_string(data.indices.size() / 3) + " triangles)";
  return std::make_unique<TriangleMesh>(std::move(data), readTransform(params, "transform"), description);
}

}  // namespace

LANCER_REGISTER_TYPE(Shape, "subdiv", makeSubdiv);

}  // namespace lancer
