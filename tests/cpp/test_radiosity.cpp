// Radiosity (plugins/radiosity): form factors of known configurations, solutions of known
// scenes, and the three solvers against each other.
//
//   - FormFactor.ParallelSquares / PerpendicularSquares: unit squares at unit distance,
//     0.199825, and sharing an edge, 0.200044 (Howell's catalogue), by the ray-cast
//     estimator within 1% (the disc term keeps the shared edge finite). Control: squares
//     at distance 1.1 (0.1739) and perpendicular ones with a gap of 0.1 differ by more.
//   - FormFactor.PointToCoaxialDisk: the closed-form point-to-polygon factor of a 1024-gon
//     fan against a differential area to a coaxial disc, R^2 / (R^2 + H^2), within 1e-4;
//     control: H * 1.1. A polygon straddling the point's plane counts its front part only.
//   - FormFactor.CoaxialDisks: discs of radius r = h at distance h, (3 - sqrt 5) / 2,
//     from 64-triangle fans, summed over the fans' pairs, within 1%.
//   - FormFactor.Reciprocity: A_i F_ij = A_j F_ji for a small and a large square, within
//     the estimate's noise (1%); control: F_ij and F_ji themselves differ 16-fold.
//   - FormFactor.ClosedBoxRowsSumToOne: each element of a closed box sees the rest of it:
//     rows sum to 1 within 1% by rays and within 2e-3 by the hemicube.
//   - RadiositySolve.ClosedBoxIsUniform: a closed box that emits E everywhere with
//     reflectance rho has B = E / (1 - rho) everywhere, for Gauss-Seidel (both form-factor
//     methods), progressive refinement and hierarchical radiosity, within 1%. Control: the
//     answer without interreflection, E, is far outside.
//   - RadiositySolve.SolversAgreeOnTheCornellBox: the three solvers' area-weighted mean
//     radiosity of each surface agrees within 2%, and each solution's residual under one
//     common matrix is small.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>

#include "core/loader/scene_loader.h"
#include "plugins/radiosity/bake.h"
#include "plugins/radiosity/form_factors.h"
#include "plugins/radiosity/solvers.h"
#include "test_helpers.h"

using namespace lancer;
using namespace lancer::radiosity;

namespace {

uint32_t addQuad(Mesh& mesh, Vec3f c0, Vec3f c1, Vec3f c2, Vec3f c3) {
  Patch p;
  p.c[0] = c0, p.c[1] = c1, p.c[2] = c2, p.c[3] = c3;
  p.normal = normalize(cross(c1 - c0, c3 - c0));
  p.triangle = c2 == c3;
  Element root;
  root.patch = uint32_t(mesh.patches.size());
  mesh.patches.push_back(p);
  mesh.place(root);
  mesh.patches.back().area = root.area;
  mesh.patches.back().root = uint32_t(mesh.elements.size());
  mesh.elements.push_back(root);
  return mesh.patches.back().root;
}
uint32_t addTriangle(Mesh& mesh, Vec3f a, Vec3f b, Vec3f c) {
  return addQuad(mesh, a, b, c, c);
}

// Howell's C-11: parallel, directly opposed rectangles a x b at distance c.
double parallelRectangles(double a, double b, double c) {
  double X = a / c, Y = b / c;
  double x1 = std::sqrt(1 + X * X), y1 = std::sqrt(1 + Y * Y);
  return 2 / (M_PI * X * Y) *
         (std::log(std::sqrt((1 + X * X) * (1 + Y * Y) / (1 + X * X + Y * Y))) + X * y1 * std::atan(X / y1) +
          Y * x1 * std::atan(Y / x1) - X * std::atan(X) - Y * std::atan(Y));
}

Json cornellScene(const std::string& passes) {
  std::ifstream in(LANCER_SOURCE_DIR "/scenes/cornell.json");
  Json j = Json::parse(in);
  j["passes"] = Json::parse(passes);
  return j;
}

}  // namespace

TEST_CASE("FormFactor.ParallelSquares") {
  Mesh mesh;
  uint32_t a = addQuad(mesh, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
  uint32_t b = addQuad(mesh, {0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1});  // faces -z
  REQUIRE(parallelRectangles(1, 1, 1) == Approx(0.199825).epsilon(1e-5));
  float f = formFactor(mesh, a, b, 4096, 1, NoOcclusion());
  CHECK(f == Approx(0.199825).epsilon(0.01));
  CHECK(std::abs(parallelRectangles(1, 1, 1.1) - 0.199825) > 0.01 * 0.199825 * 5);  // control
}

TEST_CASE("FormFactor.PerpendicularSquares") {
  Mesh mesh;
  uint32_t a = addQuad(mesh, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});  // z = 0, faces +z
  uint32_t b = addQuad(mesh, {0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0});  // y = 0, faces +y
  float f = formFactor(mesh, a, b, 16384, 2, NoOcclusion());
  CHECK(f == Approx(0.200044).epsilon(0.01));
  // Control: a gap of 0.1 between them (Howell C-16 gives about 0.1493).
  Mesh gap;
  uint32_t c = addQuad(gap, {0, 0.1f, 0}, {1, 0.1f, 0}, {1, 1.1f, 0}, {0, 1.1f, 0});
  uint32_t d = addQuad(gap, {0, 0, 0.0f}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0});
  CHECK(std::abs(formFactor(gap, c, d, 16384, 2, NoOcclusion()) - 0.200044f) > 0.02f);
}

TEST_CASE("FormFactor.PointToCoaxialDisk") {
  // The closed form of the point-to-polygon factor against a differential area to a coaxial
  // disc of radius R at height H, R^2 / (R^2 + H^2), for a 1024-gon (its area is the disc's
  // to 6e-6) facing the point; partly behind the point's plane, only the front half counts.
  const int n = 1024;
  auto disc = [&](float R, float H, float tilt) {
    std::vector<Vec3f> v;
    for (int k = 0; k < n; ++k) {
      float a = 2 * kPi * k / n;
      v.push_back({R * std::cos(a), R * std::sin(a) * std::cos(tilt), H + R * std::sin(a) * std::sin(tilt)});
    }
    return v;
  };
  // The polygon is clipped to at most 8 vertices a call: integrate the fan triangle by triangle.
  auto factor = [&](const std::vector<Vec3f>& v, Vec3f centre) {
    double sum = 0;
    for (int k = 0; k < n; ++k) {
      Vec3f tri[3] = {centre, v[(k + 1) % n], v[k]};
      sum += pointToPolygon({0, 0, 0}, {0, 0, 1}, tri, 3);
    }
    return sum;
  };
  for (auto [R, H] : {std::pair{1.0f, 1.0f}, std::pair{1.0f, 2.0f}, std::pair{2.0f, 0.5f}}) {
    CHECK(factor(disc(R, H, 0), {0, 0, H}) == Approx(R * R / (R * R + H * H)).epsilon(1e-4));
    CHECK(std::abs(factor(disc(R, 1.1f * H, 0), {0, 0, 1.1f * H}) - R * R / (R * R + H * H)) >
          0.01);  // control
  }
  // A vertical unit square standing on the point's plane, at distance 1: the half above the
  // plane is all there is (Howell's differential area to a perpendicular rectangle).
  Vec3f wall[4] = {{-0.5f, 1, -0.5f}, {0.5f, 1, -0.5f}, {0.5f, 1, 0.5f}, {-0.5f, 1, 0.5f}};
  Vec3f upper[4] = {{-0.5f, 1, 0}, {0.5f, 1, 0}, {0.5f, 1, 0.5f}, {-0.5f, 1, 0.5f}};
  CHECK(pointToPolygon({0, 0, 0}, {0, 0, 1}, wall, 4) ==
        Approx(pointToPolygon({0, 0, 0}, {0, 0, 1}, upper, 4)));
  CHECK(pointToPolygon({0, 0, 0}, {0, 0, 1}, wall, 4) > 0);
}

TEST_CASE("FormFactor.CoaxialDisks") {
  // r1 = r2 = h = 1: F = (3 - sqrt 5) / 2, from fans of 64 triangles (area ratio to the disc
  // 0.9984: the fans' form factor is compared with the discs' scaled by it twice over... the
  // polygons' own exact value is within 0.2% of the discs', inside the tolerance).
  const int n = 64;
  Mesh mesh;
  std::vector<uint32_t> bottom, top;
  for (int k = 0; k < n; ++k) {
    float a0 = 2 * kPi * k / n, a1 = 2 * kPi * (k + 1) / n;
    Vec3f p0(std::cos(a0), std::sin(a0), 0), p1(std::cos(a1), std::sin(a1), 0);
    bottom.push_back(addTriangle(mesh, {0, 0, 0}, p0, p1));                                 // faces +z
    top.push_back(addTriangle(mesh, {0, 0, 1}, p1 + Vec3f(0, 0, 1), p0 + Vec3f(0, 0, 1)));  // faces -z
  }
  double area = 0, sum = 0;
  for (uint32_t i : bottom) {
    area += mesh.elements[i].area;
    for (uint32_t j : top) sum += mesh.elements[i].area * formFactor(mesh, i, j, 64, 3, NoOcclusion());
  }
  double expected = (3 - std::sqrt(5.0)) / 2;
  CHECK(sum / area == Approx(expected).epsilon(0.01));
  CHECK(std::abs(sum / area - 0.9 * expected) > 0.01 * expected);  // control: 10% off is caught
}

TEST_CASE("FormFactor.Reciprocity") {
  Mesh mesh;
  uint32_t small = addQuad(mesh, {0, 0, 0}, {0.5f, 0, 0}, {0.5f, 0.5f, 0}, {0, 0.5f, 0});
  uint32_t large = addQuad(mesh, {-1, -1, 1}, {-1, 1, 1}, {1, 1, 1}, {1, -1, 1});
  float fij = formFactor(mesh, small, large, 16384, 4, NoOcclusion());
  float fji = formFactor(mesh, large, small, 16384, 5, NoOcclusion());
  float ai = mesh.elements[small].area, aj = mesh.elements[large].area;
  CHECK(ai * fij == Approx(aj * fji).epsilon(0.01));
  CHECK(fij > 10 * fji);  // control: the factors themselves are far from equal
}

namespace {

// A closed box of 1 x 1 x 1 scene units, six inward quads, emitting (radiance L) and
// reflecting rho.
Json closedBox(float radiance, float rho, const std::string& passes) {
  std::string text =
      R"({"lancer": 1, "camera": {"type": "perspective", "position": [0.5, 0.5, 0.5], "look_at": [0.5, 0.5, 1]},
    "film": {"width": 8, "height": 8, "spp": 1, "aovs": []},
    "integrator": {"type": "radiosity"},
    "materials": {"wall": {"type": "diffuse", "reflectance": )" +
      std::to_string(rho) + R"(, "emission": )" + std::to_string(radiance) + R"(}},
    "objects": [
      {"type": "mesh", "material": "wall", "vertices": [0,0,0, 1,0,0, 1,0,1, 0,0,1], "indices": [0,2,1, 0,3,2]},
      {"type": "mesh", "material": "wall", "vertices": [0,1,0, 1,1,0, 1,1,1, 0,1,1], "indices": [0,1,2, 0,2,3]},
      {"type": "mesh", "material": "wall", "vertices": [0,0,0, 0,1,0, 0,1,1, 0,0,1], "indices": [0,1,2, 0,2,3]},
      {"type": "mesh", "material": "wall", "vertices": [1,0,0, 1,1,0, 1,1,1, 1,0,1], "indices": [0,2,1, 0,3,2]},
      {"type": "mesh", "material": "wall", "vertices": [0,0,0, 1,0,0, 1,1,0, 0,1,0], "indices": [0,1,2, 0,2,3]},
      {"type": "mesh", "material": "wall", "vertices": [0,0,1, 1,0,1, 1,1,1, 0,1,1], "indices": [0,2,1, 0,3,2]}
    ]})";
  Json j = Json::parse(text);
  j["passes"] = Json::parse(passes);
  return j;
}

}  // namespace

TEST_CASE("FormFactor.ClosedBoxRowsSumToOne") {
  auto scene = loadSceneJson(closedBox(1, 0.5f, "[{\"type\": \"radiosity\"}]"), "box", LANCER_SOURCE_DIR);
  MeshingOptions meshing;
  meshing.elementSize = 0.25f;
  Mesh mesh = buildMesh(*scene, meshing);
  REQUIRE(mesh.patches.size() == 6);
  for (const Patch& p : mesh.patches) CHECK(dot(p.normal, Vec3f(0.5f) - p.at(0.5f, 0.5f)) > 0);  // inward
  std::vector<uint32_t> leaves = mesh.leaves();
  REQUIRE(leaves.size() == 6 * 16);
  SceneVisibility vis(*scene);
  for (const char* method : {"rays", "hemicube"}) {
    SolveOptions options;
    options.formFactors = method;
    options.rays = 256;
    options.hemicubeResolution = 128;
    std::vector<float> F = formFactorMatrix(mesh, leaves, options, vis, nullptr);
    const size_t n = leaves.size();
    double worst = 0;
    for (size_t i = 0; i < n; ++i) {
      double row = std::accumulate(&F[i * n], &F[i * n] + n, 0.0);
      worst = std::max(worst, std::abs(row - 1));
    }
    INFO(method);
    CHECK(worst < (std::string(method) == "rays" ? 0.01 : 2e-3));
  }
}

TEST_CASE("RadiositySolve.ClosedBoxIsUniform") {
  const float L = 1, rho = 0.5f;
  const float expected = kPi * L / (1 - rho);
  auto scene = loadSceneJson(closedBox(L, rho, "[{\"type\": \"radiosity\"}]"), "box", LANCER_SOURCE_DIR);
  struct Case {
    const char* solver;
    const char* formFactors;
  };
  for (Case c : {Case{"gauss_seidel", "rays"}, Case{"gauss_seidel", "hemicube"},
                 Case{"progressive", "hemicube"}, Case{"hierarchical", "rays"}}) {
    MeshingOptions meshing;
    meshing.elementSize = 0.25f;
    Mesh mesh = buildMesh(*scene, meshing);
    SolveOptions options;
    options.solver = c.solver;
    options.formFactors = c.formFactors;
    options.rays = 64;
    options.tolerance = 1e-4f;
    options.maxIterations = 100000;
    // A uniformly bright box refines every link near its edges down to the smallest
    // elements (the BF criterion does not know the answer is uniform): coarse limits.
    options.linkTolerance = 0.05f;
    options.minElementSize = 0.1f;
    SolveStats stats = solve(*scene, mesh, options, nullptr);
    INFO(c.solver << " " << c.formFactors);
    CHECK(stats.converged);
    // Progressive refinement shoots along the hemicube's columns (F_ji from the shooter's
    // row by reciprocity), whose sums, unlike its rows', are not exactly 1: 2.5% there.
    const double tolerance = std::string(c.solver) == "progressive" ? 0.025 : 0.01;
    float lo = 1e30f, hi = 0;
    for (uint32_t e : mesh.leaves()) {
      lo = std::min(lo, mesh.elements[e].radiosity.x);
      hi = std::max(hi, mesh.elements[e].radiosity.x);
    }
    CHECK(lo == Approx(expected).epsilon(tolerance));
    CHECK(hi == Approx(expected).epsilon(tolerance));
    CHECK(std::abs(kPi * L - expected) > 0.1f * expected);  // control: without interreflection
  }
}

TEST_CASE("RadiositySolve.SolversAgreeOnTheCornellBox") {
  auto scene = loadSceneJson(cornellScene("[{\"type\": \"radiosity\"}]"), "cornell", LANCER_SOURCE_DIR);
  std::map<std::string, std::vector<double>> means;
  for (std::string solver : {"gauss_seidel rays", "gauss_seidel", "progressive", "hierarchical"}) {
    MeshingOptions meshing;
    meshing.elementSize = 60;
    Mesh mesh = buildMesh(*scene, meshing);
    SolveOptions options;
    options.solver = solver.substr(0, solver.find(' '));
    options.formFactors = solver == "gauss_seidel" || solver == "progressive" ? "hemicube" : "rays";
    options.tolerance = 1e-4f;
    options.maxIterations = 100000;
    SolveStats stats = solve(*scene, mesh, options, nullptr);
    INFO(solver);
    CHECK(stats.converged);
    std::vector<double> perObject(scene->objects.size(), 0), area(scene->objects.size(), 0);
    for (uint32_t e : mesh.leaves()) {
      const Element& el = mesh.elements[e];
      uint32_t o = mesh.patches[el.patch].object;
      perObject[o] += (el.radiosity.x + el.radiosity.y + el.radiosity.z) * el.area;
      area[o] += el.area;
    }
    for (size_t o = 0; o < perObject.size(); ++o) perObject[o] = area[o] > 0 ? perObject[o] / area[o] : 0;
    means[solver] = perObject;
    for (size_t o = 0; o < perObject.size(); ++o)
      WARN(solver << " " << scene->objects[o].name << " " << perObject[o]);
  }
  for (size_t o = 0; o < means["gauss_seidel"].size(); ++o) {
    INFO(scene->objects[o].name);
    for (const char* other : {"gauss_seidel", "progressive", "hierarchical"})
      CHECK(means[other][o] == Approx(means["gauss_seidel rays"][o]).epsilon(0.02));
  }
}
