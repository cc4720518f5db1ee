// Mesh file loaders: valid samples in tests/data, corrupt ones in tests/broken_scenes/meshes
// (each with its exact message), and the real assets of ../shared/assets when present.
//
// The binary PLY samples were written by a throwaway script: quad_binary_{le,be}.ply carry the
// same values as quad_ascii.ply; truncated_binary.ply is quad_binary_le.ply less its last 6
// bytes; binary_index_out_of_range.ply, binary_nan.ply and binary_short_face.ply hold x y z
// floats and faces as 'list uchar int'.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/geometry/mesh_data.h"

#ifndef LANCER_SOURCE_DIR
#error "LANCER_SOURCE_DIR must name the repository root"
#endif

using lancer::loadMeshFile;
using lancer::MeshData;
using lancer::Vec2f;
using lancer::Vec3f;
namespace fs = std::filesystem;

namespace {

const std::string kDataDir = LANCER_SOURCE_DIR "/tests/data/";
const std::string kBrokenDir = LANCER_SOURCE_DIR "/tests/broken_scenes/meshes/";

MeshData loadData(const std::string& file) { return loadMeshFile(kDataDir + file, file); }
MeshData loadBroken(const std::string& file) { return loadMeshFile(kBrokenDir + file, file); }

bool sameVec(const Vec3f& a, const Vec3f& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }
bool sameVec(const Vec2f& a, const Vec2f& b) { return a.x == b.x && a.y == b.y; }

// Every index valid, attribute arrays empty or one per position.
void checkConsistent(const MeshData& m) {
  REQUIRE(m.indices.size() % 3 == 0);
  size_t badIndices = 0;
  for (uint32_t i : m.indices) badIndices += i >= m.positions.size();
  REQUIRE(badIndices == 0);
  REQUIRE((m.normals.empty() || m.normals.size() == m.positions.size()));
  REQUIRE((m.uvs.empty() || m.uvs.size() == m.positions.size()));
}

Vec3f faceNormal(const MeshData& m, size_t tri) {
  const uint32_t* t = &m.indices[3 * tri];
  const std::vector<Vec3f>& p = m.positions;
  return normalize(cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]]));
}

struct Broken {
  const char* file;
  const char* message;
};

const Broken kBrokenObj[] = {
    {"bad_vertex.obj", "bad_vertex.obj:3: expected a number, got 'abc'"},
    {"missing_coordinate.obj", "missing_coordinate.obj:3: 'v' needs at least 3 numbers, got 2"},
    {"nan_vertex.obj", "nan_vertex.obj:3: non-finite coordinate 'nan'"},
    {"huge_normal.obj", "huge_normal.obj:5: non-finite coordinate '1e39'"},
    {"too_many_numbers.obj", "too_many_numbers.obj:4: 'vn' takes at most 3 numbers"},
    {"index_out_of_range.obj",
     "index_out_of_range.obj:6: vertex index 9 out of range (3 vertices)"},
    {"negative_index_out_of_range.obj",
     "negative_index_out_of_range.obj:4: vertex index -4 out of range (3 vertices)"},
    {"index_zero.obj", "index_zero.obj:4: vertex index 0 is invalid (OBJ indices start at 1)"},
    {"short_face.obj", "short_face.obj:4: face has 2 vertices, needs at least 3"},
    {"malformed_index.obj", "malformed_index.obj:4: malformed face vertex '2a'"},
    {"trailing_slash.obj", "trailing_slash.obj:4: malformed face vertex '2/1/'"},
    {"uv_index_out_of_range.obj",
     "uv_index_out_of_range.obj:5: texture coordinate index 5 out of range "
     "(1 texture coordinate)"},
    {"normal_index_out_of_range.obj",
     "normal_index_out_of_range.obj:6: normal index 3 out of range (2 normals)"},
    {"no_faces.obj", "no_faces.obj: no triangles"},
};

const Broken kBrokenPly[] = {
    {"bad_magic.ply", "bad_magic.ply:1: not a PLY file (the first line is not 'ply')"},
    {"bad_format.ply",
     "bad_format.ply:2: unsupported PLY format 'binary_middle_endian' "
     "(expected ascii, binary_little_endian or binary_big_endian)"},
    {"bad_version.ply", "bad_version.ply:2: unsupported PLY version '2.0'"},
    {"bad_header.ply", "bad_header.ply:3: malformed element line (expected 'element NAME COUNT')"},
    {"bad_property_type.ply", "bad_property_type.ply:5: unknown property type 'float16'"},
    {"unknown_keyword.ply", "unknown_keyword.ply:3: unknown header keyword 'elemnt'"},
    {"missing_y.ply", "missing_y.ply:3: element 'vertex' has no property 'y'"},
    {"no_end_header.ply", "no_end_header.ply: file ends inside the PLY header (no 'end_header')"},
    {"face_without_indices.ply",
     "face_without_indices.ply:7: element 'face' has no list property 'vertex_indices'"},
    {"truncated_ascii.ply",
     "truncated_ascii.ply:13: unexpected end of file in element 'face' (read 1 of 2)"},
    {"short_vertex_line.ply",
     "short_vertex_line.ply:11: missing value for property 'z' of element 'vertex'"},
    {"extra_values.ply", "extra_values.ply:11: too many values for element 'vertex'"},
    {"bad_ascii_value.ply", "bad_ascii_value.ply:12: expected a number, got 'x'"},
    {"inf_ascii.ply", "inf_ascii.ply:12: non-finite value '-inf' for property 'y'"},
    {"ascii_index_out_of_range.ply",
     "ascii_index_out_of_range.ply:14: vertex index 7 out of range (3 vertices)"},
    {"ascii_short_face.ply", "ascii_short_face.ply:13: face has 2 vertices, needs at least 3"},
    {"ascii_float_index.ply", "ascii_float_index.ply:13: expected an integer, got '1.5'"},
    {"no_faces.ply", "no_faces.ply: no triangles"},
    {"truncated_binary.ply",
     "truncated_binary.ply: unexpected end of binary data in element 'face' (read 0 of 1)"},
    {"binary_index_out_of_range.ply",
     "binary_index_out_of_range.ply: binary data: face 1: vertex index 9 out of range "
     "(4 vertices)"},
    {"binary_nan.ply", "binary_nan.ply: binary data: vertex 2: non-finite value for property 'y'"},
    {"binary_short_face.ply",
     "binary_short_face.ply: binary data: face 1 has 2 vertices, needs at least 3"},
};

// The shared assets folder (not redistributed with lancer): $LANCER_ASSETS, else the one
// beside the repository.
std::string assetsDir() {
  const char* env = std::getenv("LANCER_ASSETS");
  return env && *env ? env : LANCER_SOURCE_DIR "/../shared/assets";
}

}  // namespace

TEST_CASE("MeshIO.ObjCubeWithUvNormals") {
  MeshData m = loadData("cube.obj");
  checkConsistent(m);
  // 6 quads of 4 corners each, no two sharing their (position, normal) pair.
  REQUIRE(m.positions.size() == 24);
  REQUIRE(m.normals.size() == 24);
  REQUIRE(m.uvs.size() == 24);
  REQUIRE(m.indices.size() == 36);
  // Positions keep their file index when first used: face 1 is "1/1/1 4/2/1 3/3/1 2/4/1".
  REQUIRE(std::vector<uint32_t>(m.indices.begin(), m.indices.begin() + 6) ==
          std::vector<uint32_t>{0, 3, 2, 0, 2, 1});
  CHECK(sameVec(m.positions[3], Vec3f(0, 1, 0)));
  CHECK(sameVec(m.uvs[0], Vec2f(0, 0)));
  CHECK(sameVec(m.uvs[3], Vec2f(1, 0)));
  CHECK(sameVec(m.uvs[2], Vec2f(1, 1)));
  CHECK(sameVec(m.normals[0], Vec3f(0, 0, -1)));
  // Winding survives triangulation and de-indexing: each triangle's right-hand normal is the
  // normal its corners were given, and that normal points out of the cube.
  for (size_t t = 0; t < 12; ++t) {
    INFO("triangle " << t);
    Vec3f n = faceNormal(m, t);
    const uint32_t* tri = &m.indices[3 * t];
    for (int k = 0; k < 3; ++k) CHECK(sameVec(m.normals[tri[k]], n));
    Vec3f centre = (m.positions[tri[0]] + m.positions[tri[1]] + m.positions[tri[2]]) / 3.0f;
    CHECK(dot(n, centre - Vec3f(0.5f)) > 0);
  }
}

TEST_CASE("MeshIO.ObjPolygonCrlfRelativeIndices") {
  MeshData m = loadData("pentagon_crlf.obj");
  checkConsistent(m);
  REQUIRE(m.positions.size() == 5);
  REQUIRE(m.normals.empty());
  REQUIRE(m.uvs.empty());
  REQUIRE(m.indices == std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 3, 4});
  CHECK(sameVec(m.positions[1], Vec3f(2, 0, 0)));  // its line ends in a comment
  CHECK(sameVec(m.positions[4], Vec3f(-1, 1, 0)));
}

TEST_CASE("MeshIO.ObjMixedAttributesAreFilled") {
  MeshData m = loadData("mixed_attributes.obj");
  checkConsistent(m);
  // Positions 1 and 3 are used with and without attributes, so each is duplicated once.
  REQUIRE(m.positions.size() == 6);
  REQUIRE(m.indices == std::vector<uint32_t>{0, 1, 2, 4, 5, 3});
  for (uint32_t i : {0u, 1u, 2u}) CHECK(sameVec(m.uvs[i], Vec2f(0.5f, 0.25f)));
  for (uint32_t i : {3u, 4u, 5u}) CHECK(sameVec(m.uvs[i], Vec2f(0, 0)));
  for (uint32_t i = 0; i < 6; ++i) CHECK(sameVec(m.normals[i], Vec3f(0, 0, 1)));
  CHECK(sameVec(m.positions[4], Vec3f(0, 0, 0)));
  CHECK(sameVec(m.positions[5], Vec3f(1, 1, 0)));
}

TEST_CASE("MeshIO.ObjForwardReference") {
  MeshData m = loadData("forward_reference.obj");
  REQUIRE(m.positions.size() == 3);
  REQUIRE(m.indices == std::vector<uint32_t>{0, 1, 2});
}

TEST_CASE("MeshIO.PlyQuadAsciiAndBinaryAgree") {
  MeshData a = loadData("quad_ascii.ply");
  checkConsistent(a);
  REQUIRE(a.positions.size() == 4);
  REQUIRE(a.normals.size() == 4);
  REQUIRE(a.uvs.size() == 4);
  REQUIRE(a.indices == std::vector<uint32_t>{0, 1, 2, 0, 2, 3});
  CHECK(sameVec(a.positions[0], Vec3f(-0.5f, -0.5f, 0)));
  CHECK(sameVec(a.positions[2], Vec3f(0.5f, 0.5f, 0.125f)));  // z is a double
  CHECK(sameVec(a.uvs[1], Vec2f(1, 0)));
  CHECK(sameVec(a.uvs[3], Vec2f(0, 1)));
  for (const Vec3f& n : a.normals) CHECK(sameVec(n, Vec3f(0, 0, 1)));

  for (const char* file : {"quad_binary_le.ply", "quad_binary_be.ply"}) {
    INFO(file);
    MeshData b = loadData(file);
    REQUIRE(b.indices == a.indices);
    REQUIRE(b.positions.size() == a.positions.size());
    REQUIRE(b.normals.size() == a.normals.size());
    REQUIRE(b.uvs.size() == a.uvs.size());
    for (size_t i = 0; i < a.positions.size(); ++i) {
      CHECK(sameVec(a.positions[i], b.positions[i]));
      CHECK(sameVec(a.normals[i], b.normals[i]));
      CHECK(sameVec(a.uvs[i], b.uvs[i]));
    }
  }
}

TEST_CASE("MeshIO.CorruptObjFiles") {
  for (const Broken& b : kBrokenObj) {
    INFO(b.file);
    CHECK_THROWS_AS(loadBroken(b.file), lancer::Error);
    CHECK_THROWS_WITH(loadBroken(b.file), b.message);
  }
}

TEST_CASE("MeshIO.CorruptPlyFiles") {
  for (const Broken& b : kBrokenPly) {
    INFO(b.file);
    CHECK_THROWS_AS(loadBroken(b.file), lancer::Error);
    CHECK_THROWS_WITH(loadBroken(b.file), b.message);
  }
}

TEST_CASE("MeshIO.EveryCorruptSampleHasAnExpectedMessage") {
  std::set<std::string> listed;
  for (const Broken& b : kBrokenObj) listed.insert(b.file);
  for (const Broken& b : kBrokenPly) listed.insert(b.file);
  for (const auto& entry : fs::directory_iterator(kBrokenDir)) {
    INFO(entry.path().filename().string() << " needs an entry in kBrokenObj or kBrokenPly");
    CHECK(listed.count(entry.path().filename().string()) == 1);
  }
}

TEST_CASE("MeshIO.FileErrors") {
  REQUIRE_THROWS_WITH(loadMeshFile(kDataDir + "cube.stl", "meshes/cube.stl"),
                      "meshes/cube.stl: unsupported mesh format '.stl' (expected .obj or .ply)");
  REQUIRE_THROWS_WITH(loadMeshFile(kDataDir + "cube", "cube"),
                      "cube: unsupported mesh file (no extension; expected .obj or .ply)");
  REQUIRE_THROWS_WITH(loadMeshFile(kDataDir + "absent.obj", "meshes/absent.obj"),
                      "meshes/absent.obj: cannot open file (No such file or directory)");

  fs::path dir = fs::temp_directory_path() / "lancer_test_mesh_io_dir.obj";
  fs::create_directories(dir);
  CHECK_THROWS_WITH(loadMeshFile(dir.string(), "dir.obj"),
                    "dir.obj: cannot read file (Is a directory)");
  fs::remove(dir);
}

TEST_CASE("MeshIO.ExtensionIsCaseInsensitive") {
  fs::path copy = fs::temp_directory_path() / "lancer_test_mesh_io_Cube.OBJ";
  fs::copy_file(kDataDir + "cube.obj", copy, fs::copy_options::overwrite_existing);
  MeshData m = loadMeshFile(copy.string(), "Cube.OBJ");
  fs::remove(copy);
  REQUIRE(m.indices.size() == 36);
}

TEST_CASE("MeshIO.RealAssets") {
  std::string dir = assetsDir();
  if (!fs::is_directory(dir)) {
    WARN("MeshIO.RealAssets skipped: the assets folder " << dir
         << " is absent (set LANCER_ASSETS to where the shared assets are)");
    SUCCEED();
    return;
  }

  SECTION("bunny, ascii PLY with extra vertex properties") {
    MeshData m = loadMeshFile(dir + "/meshes/bun_zipper_res4.ply", "bun_zipper_res4.ply");
    checkConsistent(m);
    CHECK(m.positions.size() == 453);
    CHECK(m.indices.size() == 3 * 948);
    CHECK(m.normals.empty());
    CHECK(m.uvs.empty());
    CHECK(sameVec(m.positions[0], Vec3f(-0.0312216f, 0.126304f, 0.00514924f)));
  }
  SECTION("dragon, ascii PLY") {
    MeshData m = loadMeshFile(dir + "/meshes/dragon_vrip_res3.ply", "dragon_vrip_res3.ply");
    checkConsistent(m);
    CHECK(m.positions.size() == 22998);
    CHECK(m.indices.size() == 3 * 47794);
  }
  SECTION("Cornell box, OBJ with CRLF, relative indices and quads") {
    MeshData m = loadMeshFile(dir + "/cornell/CornellBox-Original.obj", "CornellBox-Original.obj");
    checkConsistent(m);
    CHECK(m.positions.size() == 72);
    CHECK(m.indices.size() == 3 * 36);
    CHECK(m.normals.empty());
    CHECK(m.uvs.empty());
  }
}
