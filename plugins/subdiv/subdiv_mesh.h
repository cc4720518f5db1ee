// The control mesh of a "subdiv" shape and its two refinements with OpenSubdiv:
// uniform Catmull-Clark levels (Far::TopologyRefiner + PrimvarRefiner, optionally pushed to
// the limit surface), and adaptive tessellation of the limit surface face by face (Bfr),
// with one tessellation rate per edge so that the faces on both sides agree (no cracks).
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/geometry/mesh_data.h"

namespace lancer::subdiv {

struct Crease {
  int v0 = 0, v1 = 0;
  float sharpness = 0;  // Sdc sharpness: >= 10 is infinitely sharp
};

struct ControlMesh {
  std::vector<Vec3d> vertices;
  std::vector<int> faceSizes;    // vertices per face (3 or more)
  std::vector<int> faceIndices;  // concatenated, counter-clockwise seen from outside
  std::vector<Crease> creases;
  bool sharpCorners = true;      // boundary: Sdc VTX_BOUNDARY_EDGE_AND_CORNER, else EDGE_ONLY
};

struct Stats {
  size_t vertices = 0, faces = 0;  // of the refined mesh before triangulation (uniform)
  int minRate = 0, maxRate = 0;    // edge rates used (adaptive)
};

// Uniform refinement to `level`; `limit` projects the last level's vertices to the limit
// surface (and gives them limit normals). The quads are split along their shorter diagonal.
// Throws lancer::Error (message without a file prefix) on bad topology.
MeshData refineUniform(const ControlMesh& mesh, int level, bool limit, Stats* stats);

// Bfr tessellation of the limit surface. Each control edge gets the rate
// clamp(round(rate * length / mean edge length), 1, maxRate), used by both its faces;
// points on shared vertices and edges are evaluated once and shared, so the mesh is
// watertight wherever the control mesh is closed.
// reserve(vertices, triangles) is called with an upper bound of the output's size once the
// edge rates are known, before any point is evaluated (the memory budget's check).
using Reserve = std::function<void(uint64_t vertices, uint64_t triangles)>;
MeshData tessellateAdaptive(const ControlMesh& mesh, double rate, int maxRate, Stats* stats,
                            const Reserve& reserve = {});

// Checks a crease names an edge of the mesh: returns false if not.
bool hasEdge(const ControlMesh& mesh, int v0, int v1);

// A polygon-preserving OBJ read: `v` and `f` lines only (f accepts v, v/vt, v//vn, v/vt/vn and
// negative indices; other statements are ignored). Errors "NAME:LINE: message".
ControlMesh readPolygonObj(const std::string& path, const std::string& displayName);

}  // namespace lancer::subdiv
