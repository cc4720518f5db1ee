// subdiv (plugin "subdiv"): Catmull-Clark surfaces by OpenSubdiv. The cube's limit surface
// against values known in closed form (Halstead et al. 1993's limit masks), inside the cube and
// with its symmetries; infinitely sharp creases; uniform vertex counts; watertight adaptive
// tessellation; parameter and OBJ errors.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "core/geometry/triangle_mesh.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

const char* kCube = R"("vertices": [[-1,-1,-1],[1,-1,-1],[-1,1,-1],[1,1,-1],[-1,-1,1],[1,-1,1],[-1,1,1],[1,1,1]],
  "faces": [[0,2,3,1],[4,5,7,6],[0,1,5,4],[2,6,7,3],[0,4,6,2],[1,3,7,5]])";

std::unique_ptr<Shape> subdivShape(const std::string& extra, const char* mesh = kCube) {
  std::string text = std::string(R"({"type": "subdiv", )") + mesh + (extra.empty() ? "" : ", " + extra) + "}";
  return test::build<Shape>(TypeCategory::Shape, Json::parse(text));
}

struct MeshView {
  std::vector<Vec3f> points;  // the referenced vertices
  std::vector<std::array<uint32_t, 3>> triangles;
};

MeshView view(const Shape& shape) {
  const TriangleMesh* mesh = shape.triangleMesh();
  REQUIRE(mesh != nullptr);
  MeshView v;
  std::set<uint32_t> used;
  for (uint32_t t = 0; t < mesh->triangleCount(); ++t) {
    const uint32_t* tri = mesh->triangle(t);
    v.triangles.push_back({tri[0], tri[1], tri[2]});
    used.insert(tri, tri + 3);
  }
  for (uint32_t i : used) v.points.push_back(mesh->position(i));
  return v;
}

bool contains(const std::vector<Vec3f>& points, Vec3f q, float tolerance) {
  for (const Vec3f& p : points)
    if (length(p - q) <= tolerance) return true;
  return false;
}

// Every undirected edge shared by exactly two triangles, once in each direction (closed and
// consistently oriented); returns the number of edges.
size_t checkWatertight(const MeshView& m) {
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  for (const auto& [e, count] : directed) {
    INFO("edge " << e.first << "-" << e.second);
    REQUIRE(count == 1);
    REQUIRE(directed.count({e.second, e.first}) == 1);
  }
  return directed.size() / 2;
}

}  // namespace

TEST_CASE("Subdiv.UniformVertexCounts", "[subdiv]") {
  // Level 1 of a cube: 8 vertex points + 12 edge points + 6 face points, 24 quads.
  size_t expected[][2] = {{8, 6}, {26, 24}, {98, 96}, {386, 384}};
  for (int level = 0; level <= 3; ++level) {
    auto shape = subdivShape(R"("mode": "uniform", "level": )" + std::to_string(level));
    MeshView m = view(*shape);
    REQUIRE(m.points.size() == expected[level][0]);
    REQUIRE(m.triangles.size() == 2 * expected[level][1]);
    REQUIRE_THAT(shape->describe(), Catch::Contains(std::to_string(expected[level][0]) + " vertices, " +
                                                    std::to_string(expected[level][1]) + " faces"));
    checkWatertight(m);
  }
}

TEST_CASE("Subdiv.CubeLimitInsideAndSymmetric", "[subdiv]") {
  for (const char* mode : {R"("mode": "uniform", "level": 3)", R"("mode": "adaptive", "tessellation_rate": 6)"}) {
    INFO(mode);
    MeshView m = view(*subdivShape(mode));
    for (const Vec3f& p : m.points) {
      REQUIRE(maxComponent(abs(p)) < 1.0f);  // strictly inside the control cube
      // and outside the inscribed sphere of the corner limit points (|p| >= 0.8395 * ...)
      REQUIRE(length(p) >= 0.8395f - 1e-4f);
      // every symmetry of the cube maps the point set to itself
      REQUIRE(contains(m.points, {-p.x, p.y, p.z}, 1e-5f));
      REQUIRE(contains(m.points, {p.y, p.z, p.x}, 1e-5f));
      REQUIRE(contains(m.points, {p.y, p.x, p.z}, 1e-5f));
    }
    // Limit masks: a valence-3 corner goes to (n^2 v + 4 sum e + sum f) / (n (n + 5)) = (1/2, 1/2, 1/2);
    // the face centre (valence 4 after one step) to 68/81 = 0.839506.
    REQUIRE(contains(m.points, {0.5f, 0.5f, 0.5f}, 1e-5f));
    REQUIRE(contains(m.points, {0, 0, 68.0f / 81.0f}, 1e-5f));
    checkWatertight(m);
  }
  // Without the limit projection the level-3 control points are outside the limit surface.
  MeshView raw = view(*subdivShape(R"("mode": "uniform", "level": 3, "limit": false)"));
  REQUIRE(contains(raw.points, {0.5f, 0.5f, 0.5f}, 1e-5f) == false);
}

TEST_CASE("Subdiv.InfiniteCreasesStaySharp", "[subdiv]") {
  // All 12 edges infinitely sharp: every vertex is a corner and each edge a crease between two
  // corners, so the limit is the cube itself; points on an edge stay on its line.
  std::string all = R"("creases": [)";
  int edges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3}, {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (int k = 0; k < 12; ++k) all += (k ? ", [" : "[") + std::to_string(edges[k][0]) + "," + std::to_string(edges[k][1]) + ", \"infinite\"]";
  all += "]";
  for (const char* mode : {R"("mode": "uniform", "level": 3)", R"("mode": "adaptive", "tessellation_rate": 5)"}) {
    INFO(mode);
    MeshView m = view(*subdivShape(all + ", " + mode));
    int onEdges = 0;
    for (const Vec3f& p : m.points) {
      Vec3f a = abs(p);
      REQUIRE(std::abs(maxComponent(a) - 1) <= 1e-6f);  // on the cube's surface
      int atOne = (std::abs(a.x - 1) <= 1e-6f) + (std::abs(a.y - 1) <= 1e-6f) + (std::abs(a.z - 1) <= 1e-6f);
      onEdges += atOne >= 2;
    }
    REQUIRE(onEdges >= 12 * 4);
    REQUIRE(contains(m.points, {1, 1, 1}, 1e-6f));
    checkWatertight(m);
  }
  // One creased loop: the top face's four edges. The crease curve is the B-spline of those four
  // coplanar points and the top face keeps to their plane: z = 1 exactly, where the smooth
  // cube's limit reaches only 68/81.
  std::string loop = R"("creases": [[4,5,10],[5,7,10],[7,6,10],[6,4,10]], "mode": "adaptive", "tessellation_rate": 6)";
  MeshView creased = view(*subdivShape(loop));
  int top = 0;
  for (const Vec3f& p : creased.points) {
    REQUIRE(p.z <= 1 + 1e-6f);
    top += std::abs(p.z - 1) <= 1e-6f;
  }
  REQUIRE(top > 20);
  checkWatertight(creased);
  MeshView smooth = view(*subdivShape(R"("mode": "adaptive", "tessellation_rate": 6)"));
  for (const Vec3f& p : smooth.points) REQUIRE(p.z <= 68.0f / 81.0f + 1e-5f);
  // A semi-sharp crease lies in between: the support of the surface in the direction of the
  // top rim, (0, -1, 1) / sqrt 2, grows with the sharpness (the B-spline rim of the infinite
  // crease passes (0, -11/12, 1) at the edge's middle).
  auto support = [](const MeshView& m) {
    float h = -1e9f;
    for (const Vec3f& p : m.points) h = std::max(h, (p.z - p.y) / std::sqrt(2.0f));
    return h;
  };
  MeshView semi = view(*subdivShape(R"("creases": [[4,5,1.5],[5,7,1.5],[7,6,1.5],[6,4,1.5]], "mode": "adaptive", "tessellation_rate": 6)"));
  INFO("support: smooth " << support(smooth) << ", sharpness 1.5 " << support(semi) << ", infinite " << support(creased));
  REQUIRE(support(creased) >= (1 + 11.0f / 12) / std::sqrt(2.0f) - 1e-5f);
  REQUIRE(support(semi) > support(smooth) + 0.02f);
  REQUIRE(support(semi) < support(creased) - 0.02f);
}

TEST_CASE("Subdiv.AdaptiveIsWatertight", "[subdiv]") {
  // A box stretched 1 x 3 x 7: at rate 4 its edges get rates 1, 3, 8 from their lengths, so faces meet
  // neighbours with other rates on their other edges; plus a triangular prism capped by
  // triangles and a pentagon prism (n-gons), and extraordinary vertices everywhere.
  const char* box = R"("vertices": [[0,0,0],[1,0,0],[0,3,0],[1,3,0],[0,0,7],[1,0,7],[0,3,7],[1,3,7]],
    "faces": [[0,2,3,1],[4,5,7,6],[0,1,5,4],[2,6,7,3],[0,4,6,2],[1,3,7,5]])";
  const char* prism = R"("vertices": [[0,0,0],[2,0,0],[1,1.7,0],[0,0,1],[2,0,1],[1,1.7,1]],
    "faces": [[0,2,1],[3,4,5],[0,1,4,3],[1,2,5,4],[2,0,3,5]])";
  const char* pentagon = R"("vertices": [[1,0,0],[0.31,0.95,0],[-0.81,0.59,0],[-0.81,-0.59,0],[0.31,-0.95,0],
    [1,0,2],[0.31,0.95,2],[-0.81,0.59,2],[-0.81,-0.59,2],[0.31,-0.95,2]],
    "faces": [[4,3,2,1,0],[5,6,7,8,9],[0,1,6,5],[1,2,7,6],[2,3,8,7],[3,4,9,8],[4,0,5,9]])";
  for (const char* mesh : {box, prism, pentagon}) {
    for (double rate : {1.0, 2.5, 4.0, 9.0}) {
      INFO(mesh << " rate " << rate);
      auto shape = subdivShape(R"("tessellation_rate": )" + std::to_string(rate), mesh);
      MeshView m = view(*shape);
      size_t edges = checkWatertight(m);
      // Euler: a closed genus-0 surface has V - E + F = 2.
      REQUIRE(long(m.points.size()) - long(edges) + long(m.triangles.size()) == 2);
    }
  }
  auto box4 = subdivShape(R"("tessellation_rate": 4)", box);
  REQUIRE_THAT(box4->describe(), Catch::Contains("edge rates 1..8"));
}

TEST_CASE("Subdiv.PolygonObjAndErrors", "[subdiv]") {
  namespace fs = std::filesystem;
  fs::path dir = fs::temp_directory_path() / "lancer_test_subdiv";
  fs::create_directories(dir);
  fs::path obj = dir / "cube.obj";
  std::ofstream(obj) << "# cube\nv -1 -1 -1\nv 1 -1 -1\nv -1 1 -1\nv 1 1 -1\nv -1 -1 1\nv 1 -1 1\nv -1 1 1\nv 1 1 1\n"
                        "vn 0 0 1\nf 1//1 3//1 4//1 2//1\nf 5 6 8 7\nf 1/1 2/1 6/1 5/1\nf 3 7 8 4\nf -8 -4 -2 -6\nf 2 4 8 6\n";
  auto fromFile = test::build<Shape>(TypeCategory::Shape,
                                     {{"type", "subdiv"}, {"file", obj.string()}, {"mode", "uniform"}, {"level", 1}});
  REQUIRE(view(*fromFile).points.size() == 26);  // the same cube as inline: the quads were kept
  auto bad = [&](const std::string& text) {
    fs::path f = dir / "bad.obj";
    std::ofstream(f) << text;
    test::build<Shape>(TypeCategory::Shape, {{"type", "subdiv"}, {"file", f.string()}});
  };
  // Errors inside the file name the scene and the key first.
  std::string f = "test: x.file: " + (dir / "bad.obj").string();
  REQUIRE_THROWS_WITH(bad("v 0 0 0\nv 1 0 0\nf 1 2 3\n"), f + ":3: vertex index 3 is out of range (2 vertices so far)");
  REQUIRE_THROWS_WITH(bad("v 0 0 0\nv 1 0\n"), f + ":2: a vertex needs 3 coordinates");
  REQUIRE_THROWS_WITH(bad("v 0 0 0\nv 1 0 0\nf 1 2\n"), f + ":3: a face needs at least 3 vertices, got 2");
  REQUIRE_THROWS_WITH(bad("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2\n"), f + ":4: a face uses vertex 2 twice");
  REQUIRE_THROWS_WITH(bad("v 0 0 0\nv 1 x 0\n"), f + ":2: expected a finite number, got 'x'");
  REQUIRE_THROWS_WITH(bad("v 0 0 0\n"), f + ": no faces");
  fs::remove_all(dir);

  REQUIRE_THROWS_WITH(subdivShape(R"("creases": [[0, 7, 2]])"),
                      "test: x.creases[0]: vertices 0 and 7 are not joined by an edge of a face");
  REQUIRE_THROWS_WITH(subdivShape(R"("creases": [[0, 1, -1]])"),
                      "test: x.creases[0][2]: expected a sharpness >= 0 or \"infinite\", got -1");
  REQUIRE_THROWS_WITH(subdivShape(R"("level": 2)"), "test: x.level: applies to mode 'uniform' only");
  REQUIRE_THROWS_WITH(subdivShape(R"("mode": "uniform", "tessellation_rate": 2)"),
                      "test: x.tessellation_rate: applies to mode 'adaptive' only");
  REQUIRE_THROWS_WITH(subdivShape("", R"("vertices": [[0,0,0],[1,0,0],[0,1,0]], "faces": [[0,1,3]])"),
                      "test: x.faces[0][2]: vertex index 3 is out of range (3 vertices)");
  REQUIRE_THROWS_WITH(subdivShape("", R"("vertices": [[0,0,0],[1,0,0],[0,1,0]], "faces": [[0,1]])"),
                      "test: x.faces[0]: expected a list of 3 or more vertex indices, got [0,1]");
  REQUIRE_THROWS_WITH(subdivShape(R"("mode": "uniform", "level": 9)"), "test: x.level: expected at most 8, got 9");
}

TEST_CASE("Subdiv.RendersAsAMesh", "[subdiv]") {
  // A ray down the z axis meets the smooth cube's limit near its face centre (0, 0, 68/81),
  // with normal +z.
  auto scene = test::scene((std::string(R"({"objects":[{"type":"subdiv", "tessellation_rate": 16, )") + kCube + "}]}").c_str());
  Ray ray;
  ray.origin = {0.001f, 0.002f, 5};  // beside the vertex at the centre, not through it
  ray.direction = {0, 0, -1};
  RayHit hit;
  REQUIRE(scene->embree->intersect(ray, hit));
  SurfaceHit s = scene->objects[hit.geomId].shape->surfaceHit(ray, hit);
  INFO(scene->objects[hit.geomId].shape->describe() << " p " << s.p.x << " " << s.p.y << " " << s.p.z);
  // Triangles are chords of the convex limit: the hit is just below the face centre, by less
  // than the chordal error of a 1/16 face-wide triangle (measured 1.3e-4).
  REQUIRE(s.p.z <= 68.0f / 81.0f);
  REQUIRE(s.p.z >= 68.0f / 81.0f - 3e-4f);
  REQUIRE(length(s.ns - Vec3f(0, 0, 1)) <= 5e-3f);  // tilted by ~curvature x 0.0022 off the centre
  REQUIRE(s.ng.z > 0.99f);  // a facet next to the centre: tilted by half its width x curvature
}
