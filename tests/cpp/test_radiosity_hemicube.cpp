// The hemicube form factors (plugins/radiosity/hemicube.cpp, compiled into this test):
//
//   - Hemicube.CellsSumToOne: the normalised cells of the five faces add up to 1; the raw
//     delta factors at resolution 64 are within 1% of 1 (the normalisation is a small
//     correction) and cellFactor is them divided by their sum. Control: at resolution 4
//     the raw sum is 3.6% off, and at 64 it is not exactly 1 either.
//   - Hemicube.CoaxialDisk: a differential area to a coaxial disk of radius R at height H
//     (a 256-gon fan) is R^2 / (R^2 + H^2) within 1% at resolution 256, for (1, 1) and
//     (1, 2). Control: the value for H * 1.1 lies outside the tolerance.
//   - Hemicube.ClosedCubeSumsToOne: six squares enclosing p, seen from a tilted normal:
//     the row sums to 1 within 1e-4. Control: without the face nearest n it does not.
//   - Hemicube.SharedEdgesLeaveNoGaps: a square filling the top face, split along a
//     diagonal through cell centres: the halves add up to the top face, and differ by
//     exactly the diagonal's cells (each diagonal cell went to one half, none to neither).
//   - Hemicube.OccluderHidesExactlyTheHiddenPart: an occluder (id -1) over everything
//     leaves 0; one over the half x < 0 leaves the form factor of the half x > 0, drawn
//     alone. Control: the same occluder behind the polygon hides nothing.
//   - Hemicube.OneSidedPolygonsSeenFromBehindOnlyHide: a one-sided polygon is credited from
//     its front only, and hides from behind. Control: two-sided, it is credited from behind.
//   - Hemicube.BasePlane: a polygon behind the base plane, and the polygon p lies on, get
//     0. Control: the same polygons lifted above the near plane get a form factor.
//   - Hemicube.RotationInvariance: an off-axis disk (a coaxial one is trivially invariant)
//     seen from a tilted normal with four `up` vectors: they agree within 1%, and with the
//     closed form. Control: H * 1.1 differs by more.
//   - Hemicube.ParallelSquares: hemicubes averaged over a 16 x 16 grid on a unit square
//     give the patch form factor to a parallel unit square at distance 1, 0.199825, within
//     1.5%. Control: the closed form at distance 1.1 lies outside the tolerance.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/math/vec.h"
#include "plugins/radiosity/hemicube.h"

using namespace lancer;
using lancer::radiosity::Hemicube;
using lancer::radiosity::HemicubePolygon;

namespace {

constexpr float kNear = 1e-3f;

HemicubePolygon quad(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& d, int id) {
  HemicubePolygon poly;
  poly.v[0] = a, poly.v[1] = b, poly.v[2] = c, poly.v[3] = d;
  poly.count = 4;
  poly.id = id;
  return poly;
}

HemicubePolygon triangle(const Vec3f& a, const Vec3f& b, const Vec3f& c, int id) {
  HemicubePolygon poly;
  poly.v[0] = a, poly.v[1] = b, poly.v[2] = c;
  poly.count = 3;
  poly.id = id;
  return poly;
}

// A square of half-size h at centre c, spanned by the unit vectors s and t.
HemicubePolygon square(const Vec3f& c, const Vec3f& s, const Vec3f& t, float h, int id) {
  return quad(c - s * h - t * h, c + s * h - t * h, c + s * h + t * h, c - s * h + t * h, id);
}

// A disk of radius r at centre c in the plane spanned by s and t, as a fan of `sides`
// triangles.
void addDisk(std::vector<HemicubePolygon>& polys, const Vec3f& c, const Vec3f& s, const Vec3f& t, float r,
             int sides, int id) {
  for (int k = 0; k < sides; ++k) {
    const double a0 = 2 * M_PI * k / sides, a1 = 2 * M_PI * (k + 1) / sides;
    const Vec3f p0 = c + s * float(r * std::cos(a0)) + t * float(r * std::sin(a0));
    const Vec3f p1 = c + s * float(r * std::cos(a1)) + t * float(r * std::sin(a1));
    polys.push_back(triangle(c, p0, p1, id));
  }
}

std::vector<float> formFactors(Hemicube& cube, const Vec3f& p, const Vec3f& n, const Vec3f& up,
                               const std::vector<HemicubePolygon>& polys, int ids) {
  std::vector<float> factors(ids, 0.0f);
  cube.formFactors(p, n, up, polys, kNear, factors);
  return factors;
}

// The un-normalised sum of the delta factors (hemicube.h), computed here independently.
double rawSum(int res) {
  const double cell = 2.0 / res, dA = cell * cell;
  double sum = 0;
  for (int j = 0; j < res; ++j)
    for (int i = 0; i < res; ++i) {
      const double x = -1 + (i + 0.5) * cell, y = -1 + (j + 0.5) * cell, q = x * x + y * y + 1;
      sum += dA / (M_PI * q * q);
    }
  for (int j = 0; j < res / 2; ++j)
    for (int i = 0; i < res; ++i) {
      const double u = -1 + (i + 0.5) * cell, z = (j + 0.5) * cell, q = u * u + z * z + 1;
      sum += 4 * z * dA / (M_PI * q * q);
    }
  return sum;
}

// Patch to patch: directly opposed parallel rectangles a x b at distance c (Howell's
// catalogue, C-11).
double parallelRectangles(double a, double b, double c) {
  const double x = a / c, y = b / c, x2 = 1 + x * x, y2 = 1 + y * y;
  return 2 / (M_PI * x * y) *
         (0.5 * std::log(x2 * y2 / (x2 + y2 - 1)) + x * std::sqrt(y2) * std::atan(x / std::sqrt(y2)) +
          y * std::sqrt(x2) * std::atan(y / std::sqrt(x2)) - x * std::atan(x) - y * std::atan(y));
}

bool within(double value, double expected, double relative) {
  return std::abs(value - expected) <= relative * std::abs(expected);
}

const Vec3f kX(1, 0, 0), kY(0, 1, 0), kZ(0, 0, 1);

}  // namespace

TEST_CASE("Hemicube.CellsSumToOne") {
  for (int res : {2, 16, 64}) {
    Hemicube cube(res);
    double sum = 0;
    for (int face = 0; face < 5; ++face)
      for (int y = 0; y < (face == 0 ? res : res / 2); ++y)
        for (int x = 0; x < res; ++x) sum += cube.cellFactor(face, x, y);
    CHECK(sum == Approx(1).epsilon(1e-6));
  }
  // The raw sum at 64 is a small correction away from 1 (but not 1 itself); at 4 it is not small.
  const double raw64 = rawSum(64);
  CHECK(within(raw64, 1, 0.01));
  CHECK(std::abs(raw64 - 1) > 1e-5);
  CHECK_FALSE(within(rawSum(4), 1, 0.01));
  // cellFactor is the raw delta factor divided by the raw sum.
  Hemicube cube(64);
  const double dA = (2.0 / 64) * (2.0 / 64);
  for (int x : {0, 17, 31, 32, 63})
    for (int y : {0, 5, 31}) {
      const double u = -1 + (x + 0.5) * 2 / 64, v = -1 + (y + 0.5) * 2 / 64, z = (y + 0.5) * 2 / 64;
      const double top = dA / (M_PI * std::pow(u * u + v * v + 1, 2)) / raw64;
      const double side = z * dA / (M_PI * std::pow(u * u + z * z + 1, 2)) / raw64;
      CHECK(cube.cellFactor(0, x, y) == Approx(top).epsilon(1e-5));
      for (int face = 1; face < 5; ++face) CHECK(cube.cellFactor(face, x, y) == Approx(side).epsilon(1e-5));
    }
  CHECK_THROWS_AS(Hemicube(3), Error);
  CHECK_THROWS_AS(Hemicube(0), Error);
}

TEST_CASE("Hemicube.CoaxialDisk") {
  Hemicube cube(256);
  for (auto [r, h] : {std::pair{1.0f, 1.0f}, std::pair{1.0f, 2.0f}}) {
    std::vector<HemicubePolygon> polys;
    addDisk(polys, {0, 0, h}, kX, kY, r, 256, 0);
    const float f = formFactors(cube, {0, 0, 0}, kZ, kY, polys, 1)[0];
    const double exact = r * r / (r * r + h * h), control = r * r / (r * r + 1.21 * h * h);
    INFO("R " << r << " H " << h << ": " << f << " vs " << exact);
    CHECK(within(f, exact, 0.01));
    CHECK_FALSE(within(f, control, 0.01));
  }
}

TEST_CASE("Hemicube.ClosedCubeSumsToOne") {
  const Vec3f p(0.1f, -0.2f, 0.3f), n = normalize(Vec3f(-1, 0.5f, 2)), up = normalize(Vec3f(0.3f, 1, 0.2f));
  // The cube [-1, 1]^3: faces 0-5 at x = -1, +1, y = -1, +1, z = -1, +1.
  std::vector<HemicubePolygon> polys;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      Vec3f c(0.0f), s(0.0f), t(0.0f);
      c[axis] = side ? 1.0f : -1.0f;
      s[(axis + 1) % 3] = 1, t[(axis + 2) % 3] = 1;
      polys.push_back(square(c, s, t, 1.0f, 2 * axis + side));
    }
  for (int res : {8, 64, 150}) {
    Hemicube cube(res);
    const std::vector<float> f = formFactors(cube, p, n, up, polys, 6);
    double sum = 0;
    for (float v : f) sum += v;
    INFO("resolution " << res << ": sum " << sum);
    CHECK(std::abs(sum - 1) < 1e-4);
    // Control: without the top (z = +1, nearest n) the row is short.
    std::vector<HemicubePolygon> open(polys.begin(), polys.end() - 1);
    const std::vector<float> g = formFactors(cube, p, n, up, open, 6);
    double openSum = 0;
    for (float v : g) openSum += v;
    CHECK(openSum < 1 - 0.1);
  }
}

TEST_CASE("Hemicube.SharedEdgesLeaveNoGaps") {
  const int res = 64;
  Hemicube cube(res);
  // The top face is z = 1, |x|, |y| <= 1 (up = x: t = x, b = y); the diagonal x = y passes
  // through the centres of the cells (i, i).
  std::vector<HemicubePolygon> polys = {triangle({-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, 0),
                                        triangle({-1, -1, 1}, {1, 1, 1}, {-1, 1, 1}, 1)};
  const std::vector<float> f = formFactors(cube, {0, 0, 0}, kZ, kX, polys, 2);
  double topFace = 0, diagonal = 0;
  for (int y = 0; y < res; ++y)
    for (int x = 0; x < res; ++x) topFace += cube.cellFactor(0, x, y);
  for (int i = 0; i < res; ++i) diagonal += cube.cellFactor(0, i, i);
  INFO("halves " << f[0] << " " << f[1] << ", top face " << topFace << ", diagonal " << diagonal);
  CHECK(std::abs(f[0] + f[1] - topFace) < 1e-6);
  CHECK(std::abs(std::abs(f[0] - f[1]) - diagonal) < 1e-6);
  // A gap along the diagonal would be this large.
  CHECK(diagonal > 1e-3);
  // The same with the polygons drawn in the other order, and the diagonal walked the other way.
  std::vector<HemicubePolygon> swapped = {triangle({1, 1, 1}, {-1, 1, 1}, {-1, -1, 1}, 1),
                                          triangle({1, 1, 1}, {-1, -1, 1}, {1, -1, 1}, 0)};
  const std::vector<float> g = formFactors(cube, {0, 0, 0}, kZ, kX, swapped, 2);
  CHECK(g[0] == Approx(f[0]).epsilon(1e-6));
  CHECK(g[1] == Approx(f[1]).epsilon(1e-6));
}

TEST_CASE("Hemicube.OccluderHidesExactlyTheHiddenPart") {
  Hemicube cube(128);
  const Vec3f p(0, 0, 0);
  const HemicubePolygon target = square({0, 0, 2}, kX, kY, 1.0f, 0);
  const float full = formFactors(cube, p, kZ, kY, {target}, 1)[0];
  REQUIRE(full > 0.05f);
  // A big occluder between p and the polygon hides everything.
  CHECK(formFactors(cube, p, kZ, kY, {target, square({0, 0, 1}, kX, kY, 100.0f, -1)}, 1)[0] == 0.0f);
  // One over x < 0 leaves exactly the half x > 0 (no cell centre lies on x = 0).
  const HemicubePolygon leftOccluder = quad({-50, -50, 1}, {0, -50, 1}, {0, 50, 1}, {-50, 50, 1}, -1);
  const float visible = formFactors(cube, p, kZ, kY, {leftOccluder, target}, 1)[0];
  const float rightHalf =
      formFactors(cube, p, kZ, kY, {quad({0, -1, 2}, {1, -1, 2}, {1, 1, 2}, {0, 1, 2}, 0)}, 1)[0];
  INFO("full " << full << ", visible " << visible << ", right half alone " << rightHalf);
  CHECK(visible == Approx(rightHalf).epsilon(1e-6));
  CHECK(visible == Approx(0.5 * full).epsilon(1e-5));
  // Control: behind the polygon the occluder hides nothing.
  const HemicubePolygon behind = quad({-50, -50, 3}, {0, -50, 3}, {0, 50, 3}, {-50, 50, 3}, -1);
  CHECK(formFactors(cube, p, kZ, kY, {behind, target}, 1)[0] == Approx(full).epsilon(1e-6));
}

TEST_CASE("Hemicube.OneSidedPolygonsSeenFromBehindOnlyHide") {
  Hemicube cube(128);
  const Vec3f p(0, 0, 0);
  // square(kY, kX) winds towards -z, facing p below it; square(kX, kY) faces away.
  HemicubePolygon facing = square({0, 0, 2}, kY, kX, 1.0f, 0), away = square({0, 0, 2}, kX, kY, 1.0f, 0);
  facing.oneSided = away.oneSided = true;
  const float full = formFactors(cube, p, kZ, kY, {facing}, 1)[0];
  CHECK(full > 0.05f);
  CHECK(formFactors(cube, p, kZ, kY, {away}, 1)[0] == 0.0f);
  // Control: the same polygon two-sided is credited from behind too.
  away.oneSided = false;
  CHECK(formFactors(cube, p, kZ, kY, {away}, 1)[0] == Approx(full).epsilon(1e-6));
  // Seen from behind it still hides: a one-sided square facing away in front of the target.
  HemicubePolygon shade = square({0, 0, 1}, kX, kY, 100.0f, 1);
  shade.oneSided = true;
  std::vector<float> both = formFactors(cube, p, kZ, kY, {shade, facing}, 2);
  CHECK(both[0] == 0.0f);
  CHECK(both[1] == 0.0f);
}

TEST_CASE("Hemicube.BasePlane") {
  Hemicube cube(64);
  const Vec3f p(0.3f, -0.2f, 0);
  // Behind the base plane: nothing; its mirror image above it: a form factor.
  CHECK(formFactors(cube, p, kZ, kY, {square({0, 0, -1}, kX, kY, 2.0f, 0)}, 1)[0] == 0.0f);
  CHECK(formFactors(cube, p, kZ, kY, {square({0, 0, 1}, kX, kY, 2.0f, 0)}, 1)[0] > 0.3f);
  // The polygon p lies on (and its neighbour in the base plane): nothing; lifted 0.01
  // above the base plane (10 near distances), nearly everything.
  std::vector<HemicubePolygon> floor = {square({0, 0, 0}, kX, kY, 1.0f, 0),
                                        square({2, 0, 0}, kX, kY, 1.0f, 0)};
  CHECK(formFactors(cube, p, kZ, kY, floor, 1)[0] == 0.0f);
  CHECK(formFactors(cube, p, kZ, kY, {square({0, 0, 0.01f}, kX, kY, 1.0f, 0)}, 1)[0] > 0.95f);
  // A wall standing on the base plane at the floor's edge x = 1: seen, its foot clipped at the
  // near plane.
  const float wall = formFactors(cube, p, kZ, kY, {square({1, 0, 1}, kY, kZ, 1.0f, 0)}, 1)[0];
  CHECK(wall > 0.1f);
  CHECK(wall < 0.5f);
}

TEST_CASE("Hemicube.RotationInvariance") {
  // A coaxial disk looks the same from every rotation of the cube about n (its cells
  // sample the same circle): the disk is moved off the axis by a, in a plane parallel to
  // the base plane, where dF = (1 - (H^2 + a^2 - R^2) / sqrt((H^2 + a^2 + R^2)^2 - 4 R^2 a^2)) / 2.
  Hemicube cube(128);
  const Vec3f p(1, 2, 3), n = normalize(Vec3f(1, 2, 3));
  Vec3f s, t;
  orthonormalBasis(n, s, t);
  const double r = 0.5, a = 0.8, h = 1.0;
  auto closedForm = [&](double height) {
    const double z = height * height + a * a + r * r;
    return 0.5 * (1 - (z - 2 * r * r) / std::sqrt(z * z - 4 * r * r * a * a));
  };
  std::vector<HemicubePolygon> disk, control;
  addDisk(disk, p + n * float(h) + s * float(a), s, t, float(r), 256, 0);
  addDisk(control, p + n * float(1.1 * h) + s * float(a), s, t, float(r), 256, 0);
  const std::vector<Vec3f> ups = {s, t, normalize(s + t), normalize(Vec3f(0.3f, -1, 0.7f))};
  std::vector<float> values;
  for (const Vec3f& up : ups) values.push_back(formFactors(cube, p, n, up, disk, 1)[0]);
  const float controlValue = formFactors(cube, p, n, ups[2], control, 1)[0];
  INFO("ups: " << values[0] << " " << values[1] << " " << values[2] << " " << values[3] << ", closed form "
               << closedForm(h) << ", H 1.1: " << controlValue);
  for (float v : values) {
    CHECK(within(v, values[0], 0.01));
    CHECK(within(v, closedForm(h), 0.01));
  }
  CHECK_FALSE(within(controlValue, values[0], 0.01));
  CHECK(controlValue == Approx(closedForm(1.1 * h)).epsilon(0.01));
}

TEST_CASE("Hemicube.ParallelSquares") {
  Hemicube cube(64);
  const std::vector<HemicubePolygon> target = {quad({0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}, 0)};
  const int grid = 16;
  double sum = 0;
  for (int j = 0; j < grid; ++j)
    for (int i = 0; i < grid; ++i) {
      const Vec3f p((i + 0.5f) / grid, (j + 0.5f) / grid, 0);
      sum += formFactors(cube, p, kZ, kY, target, 1)[0];
    }
  const double f = sum / (grid * grid), exact = parallelRectangles(1, 1, 1);
  INFO("patch form factor " << f << " vs " << exact);
  CHECK(exact == Approx(0.199825).epsilon(1e-5));
  CHECK(within(f, exact, 0.015));
  CHECK_FALSE(within(f, parallelRectangles(1, 1, 1.1), 0.015));
}
