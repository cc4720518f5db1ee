#include "plugins/subdiv/subdiv_mesh.h"

#include <opensubdiv/bfr/refinerSurfaceFactory.h>
#include <opensubdiv/bfr/surface.h>
#include <opensubdiv/bfr/tessellation.h>
#include <opensubdiv/far/error.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>

#include "core/error.h"

namespace lancer::subdiv {

using namespace OpenSubdiv;

namespace {

// A primvar for PrimvarRefiner: a point in double.
struct Point {
  Vec3d p;
  void Clear() { p = Vec3d(0.0); }
  void AddWithWeight(const Point& src, double w) { p += src.p * w; }
};

// Far reports topology errors through a global callback: collect them while we build.
std::mutex farErrorMutex;
std::string farError;
void collectFarError(Far::ErrorType, const char* message) {
  if (farError.empty()) farError = message ? message : "unknown OpenSubdiv error";
}

std::unique_ptr<Far::TopologyRefiner> createRefiner(const ControlMesh& mesh) {
  std::vector<Far::Index> creasePairs;
  std::vector<float> creaseWeights;
  for (const Crease& c : mesh.creases) {
    creasePairs.push_back(c.v0);
    creasePairs.push_back(c.v1);
    creaseWeights.push_back(c.sharpness);
  }
  Far::TopologyDescriptor desc;
  desc.numVertices = int(mesh.vertices.size());
  desc.numFaces = int(mesh.faceSizes.size());
  desc.numVertsPerFace = mesh.faceSizes.data();
  desc.vertIndicesPerFace = mesh.faceIndices.data();
  desc.numCreases = int(mesh.creases.size());
  desc.creaseVertexIndexPairs = creasePairs.data();
  desc.creaseWeights = creaseWeights.data();

  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(mesh.sharpCorners ? Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER
                                                    : Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  std::lock_guard<std::mutex> lock(farErrorMutex);
  farError.clear();
  Far::SetErrorCallback(collectFarError);
  std::unique_ptr<Far::TopologyRefiner> refiner(
      Factory::Create(desc, Factory::Options(Sdc::SCHEME_CATMARK, sdc)));
  Far::SetErrorCallback(nullptr);
  if (!refiner) throw Error("OpenSubdiv cannot build the topology: " + (farError.empty() ? "invalid mesh" : farError));
  return refiner;
}

// Appends the triangles of a quad a b c d (counter-clockwise), split along its shorter diagonal.
void appendQuad(MeshData& out, const std::vector<Vec3d>& p, const int* q) {
  if (lengthSquared(p[q[0]] - p[q[2]]) <= lengthSquared(p[q[1]] - p[q[3]]))
    out.indices.insert(out.indices.end(), {uint32_t(q[0]), uint32_t(q[1]), uint32_t(q[2]), uint32_t(q[0]),
                                           uint32_t(q[2]), uint32_t(q[3])});
  else
    out.indices.insert(out.indices.end(), {uint32_t(q[0]), uint32_t(q[1]), uint32_t(q[3]), uint32_t(q[1]),
                                           uint32_t(q[2]), uint32_t(q[3])});
}

// Unit normal from two tangents, turned to agree with the mean face normal around the vertex
// (OpenSubdiv's tangent order depends on the vertex's first face, not on the winding).
Vec3f orientedNormal(const Vec3d& t1, const Vec3d& t2, const Vec3d& faceSide) {
  Vec3d n = cross(t1, t2);
  double len = length(n);
  if (!(len > 0) || !std::isfinite(len)) return Vec3f(0.f);  // TriangleMesh falls back to the face normal
  n = n / len;
  return Vec3f(dot(n, faceSide) < 0 ? -n : n);
}

// Mean (area-weighted) face normal around each vertex of a triangle list.
std::vector<Vec3d> faceSides(const std::vector<Vec3d>& p, const std::vector<uint32_t>& tri) {
  std::vector<Vec3d> side(p.size());
  for (size_t t = 0; t + 2 < tri.size(); t += 3) {
    Vec3d n = cross(p[tri[t + 1]] - p[tri[t]], p[tri[t + 2]] - p[tri[t]]);
    for (int k = 0; k < 3; ++k) side[tri[t + k]] += n;
  }
  return side;
}

}  // namespace

bool hasEdge(const ControlMesh& mesh, int a, int b) {
  size_t start = 0;
  for (int n : mesh.faceSizes) {
    for (int k = 0; k < n; ++k) {
      int x = mesh.faceIndices[start + k], y = mesh.faceIndices[start + (k + 1) % n];
      if ((x == a && y == b) || (x == b && y == a)) return true;
    }
    start += n;
  }
  return false;
}

MeshData refineUniform(const ControlMesh& mesh, int level, bool limit, Stats* stats) {
  auto refiner = createRefiner(mesh);
  Far::TopologyRefiner::UniformOptions options(level);
  options.fullTopologyInLastLevel = true;  // needed by PrimvarRefiner::Limit
  if (level > 0) refiner->RefineUniform(options);

  // Interpolate the vertices level by level (each level's points are the next one's source).
  std::vector<Point> points(mesh.vertices.size());
  for (size_t i = 0; i < points.size(); ++i) points[i].p = mesh.vertices[i];
  Far::PrimvarRefinerReal<double> primvar(*refiner);
  for (int l = 1; l <= level; ++l) {
    std::vector<Point> next(refiner->GetLevel(l).GetNumVertices());
    primvar.Interpolate(l, points, next);
    points.swap(next);
  }
  const Far::TopologyLevel& last = refiner->GetLevel(level);
  std::vector<Vec3d> positions(points.size());
  std::vector<Point> tan1(points.size()), tan2(points.size());
  if (limit) {
    std::vector<Point> onLimit(points.size());
    primvar.Limit(points, onLimit, tan1, tan2);
    for (size_t i = 0; i < points.size(); ++i) positions[i] = onLimit[i].p;
  } else {
    for (size_t i = 0; i < points.size(); ++i) positions[i] = points[i].p;
  }

  MeshData out;
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    Far::ConstIndexArray v = last.GetFaceVertices(f);
    if (v.size() == 4) {
      appendQuad(out, positions, &v[0]);
    } else {  // only at level 0: a fan (faces must be convex enough to be drawn as one)
      for (int k = 1; k + 1 < v.size(); ++k)
        out.indices.insert(out.indices.end(), {uint32_t(v[0]), uint32_t(v[k]), uint32_t(v[k + 1])});
    }
  }
  for (const Vec3d& p : positions) out.positions.push_back(Vec3f(p));
  if (limit) {
    std::vector<Vec3d> side = faceSides(positions, out.indices);
    for (size_t i = 0; i < points.size(); ++i) out.normals.push_back(orientedNormal(tan1[i].p, tan2[i].p, side[i]));
  }
  if (stats) {
    stats->vertices = positions.size();
    stats->faces = size_t(last.GetNumFaces());
  }
  return out;
}

MeshData tessellateAdaptive(const ControlMesh& mesh, double rate, int maxRate, Stats* stats,
                            const Reserve& reserve) {
  auto refiner = createRefiner(mesh);
  const Far::TopologyLevel& base = refiner->GetLevel(0);

  // One rate per control edge, from its length: both faces of an edge read the same number.
  double mean = 0;
  for (int e = 0; e < base.GetNumEdges(); ++e) {
    Far::ConstIndexArray ev = base.GetEdgeVertices(e);
    mean += length(mesh.vertices[ev[0]] - mesh.vertices[ev[1]]);
  }
  mean /= std::max(1, base.GetNumEdges());
  std::vector<int> edgeRate(base.GetNumEdges());
  int lo = maxRate, hi = 1;
  for (int e = 0; e < base.GetNumEdges(); ++e) {
    Far::ConstIndexArray ev = base.GetEdgeVertices(e);
    double len = length(mesh.vertices[ev[0]] - mesh.vertices[ev[1]]);
    double r = mean > 0 ? std::round(rate * len / mean) : 1;
    edgeRate[e] = int(std::clamp(r, 1.0, double(maxRate)));
    lo = std::min(lo, edgeRate[e]);
    hi = std::max(hi, edgeRate[e]);
  }

  if (reserve) {
    // A face tessellated at its highest edge rate r: r^2 triangles for a triangle, 2 r^2 for
    // a quad, n sub-quads of rate ceil(r / 2) for an n-gon. Saturating: rates up to 2^31.
    uint64_t triangles = 0;
    for (int f = 0; f < base.GetNumFaces(); ++f) {
      Far::ConstIndexArray fe = base.GetFaceEdges(f);
      uint64_t r = 1;
      for (int k = 0; k < fe.size(); ++k) r = std::max<uint64_t>(r, uint64_t(edgeRate[fe[k]]));
      uint64_t n = uint64_t(fe.size());
      uint64_t face = n == 3 ? r * r : (n == 4 ? 2 * r * r : n * 2 * ((r + 1) / 2) * ((r + 1) / 2));
      triangles = triangles > UINT64_MAX - face ? UINT64_MAX : triangles + face;
    }
    reserve(triangles / 2 + uint64_t(base.GetNumVertices()), triangles);
  }

  Bfr::RefinerSurfaceFactory<> factory(*refiner);
  Bfr::Surface<double> surface;
  using Desc = Bfr::Surface<double>::PointDescriptor;
  const double* meshPoints = &mesh.vertices[0].x;  // Vec3d is three packed doubles
  static_assert(sizeof(Vec3d) == 3 * sizeof(double));

  std::vector<Vec3d> positions;
  std::vector<Vec3d> derivative1, derivative2;  // for normals
  std::vector<int> vertexPoint(base.GetNumVertices(), -1);  // output index of each control vertex
  std::vector<int> edgePoints(base.GetNumEdges(), -1);      // first output index of an edge's inner points
  std::vector<double> patchPoints, coords;
  std::vector<int> facets, boundary;
  MeshData out;

  auto evaluate = [&](const double uv[2]) {
    double P[3], du[3], dv[3];
    surface.Evaluate(uv, patchPoints.data(), Desc(3), P, du, dv);
    positions.push_back({P[0], P[1], P[2]});
    derivative1.push_back({du[0], du[1], du[2]});
    derivative2.push_back({dv[0], dv[1], dv[2]});
    return int(positions.size() - 1);
  };

  for (int f = 0; f < base.GetNumFaces(); ++f) {
    if (!factory.InitVertexSurface(f, &surface)) continue;  // no limit surface (a hole)
    Far::ConstIndexArray fv = base.GetFaceVertices(f), fe = base.GetFaceEdges(f);
    int n = fv.size();
    std::vector<int> rates(n);
    for (int k = 0; k < n; ++k) rates[k] = edgeRate[fe[k]];
    Bfr::Tessellation tess(surface.GetParameterization(), n, rates.data(), Bfr::Tessellation::Options());
    if (!tess.IsValid()) throw Error("OpenSubdiv cannot tessellate face " + std::to_string(f));
    patchPoints.resize(size_t(surface.GetNumPatchPoints()) * 3);
    surface.PreparePatchPoints(meshPoints, Desc(3), patchPoints.data(), Desc(3));
    coords.resize(size_t(tess.GetNumCoords()) * 2);
    tess.GetCoords(coords.data());

    // Boundary coordinates come first, counter-clockwise from vertex 0: each face vertex k,
    // then the rates[k] - 1 inner points of edge k (from vertex k towards vertex k + 1).
    boundary.assign(tess.GetNumBoundaryCoords(), -1);
    int b = 0;
    for (int k = 0; k < n; ++k) {
      int& vp = vertexPoint[fv[k]];
      if (vp < 0) vp = evaluate(&coords[2 * b]);
      boundary[b++] = vp;
      int inner = rates[k] - 1, e = fe[k];
      bool forward = base.GetEdgeVertices(e)[0] == fv[k];  // the edge's own direction
      if (edgePoints[e] < 0) {
        // First face to reach this edge: evaluate its points, stored in the edge's direction.
        edgePoints[e] = int(positions.size());
        for (int j = 0; j < inner; ++j) evaluate(&coords[2 * (b + (forward ? j : inner - 1 - j))]);
      }
      for (int j = 0; j < inner; ++j) boundary[b + j] = edgePoints[e] + (forward ? j : inner - 1 - j);
      b += inner;
    }
    // Interior points belong to this face alone.
    int interiorOffset = int(positions.size()) - tess.GetNumBoundaryCoords();
    for (int c = tess.GetNumBoundaryCoords(); c < tess.GetNumCoords(); ++c) evaluate(&coords[2 * c]);
    facets.resize(size_t(tess.GetNumFacets()) * 3);
    tess.GetFacets(facets.data());
    tess.TransformFacetCoordIndices(facets.data(), boundary.data(), interiorOffset);
    for (int idx : facets) out.indices.push_back(uint32_t(idx));
  }

  for (const Vec3d& p : positions) out.positions.push_back(Vec3f(p));
  std::vector<Vec3d> side = faceSides(positions, out.indices);
  for (size_t i = 0; i < positions.size(); ++i)
    out.normals.push_back(orientedNormal(derivative1[i], derivative2[i], side[i]));
  if (stats) {
    stats->vertices = positions.size();
    stats->faces = out.indices.size() / 3;
    stats->minRate = lo;
    stats->maxRate = hi;
  }
  return out;
}

}  // namespace lancer::subdiv
