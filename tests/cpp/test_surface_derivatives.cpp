// SurfaceHit's surface derivatives (dpdu, dpdv, dndu, dndv) for every shape kind, by one
// property: from a hit p with (u, v), two neighbouring rays aimed at p -+ eps t (t a unit
// tangent, three of them per hit) hit at p+ and p- with (u+, v+) and (u-, v-), and
//     p+ - p-   = dpdu du + dpdv dv    (du = u+ - u-, dv = v+ - v-)
//     ns+ - ns- = dndu du + dndv dv
// hold to a relative 1e-3 (the normals with an absolute floor of 1e-6, 16 float ulps of a
// unit vector, for surfaces whose normal hardly turns over 2 eps). The differences are
// central, so the Taylor remainder is O(eps^2): with eps = 2e-3 of the object's size it is
// ~1e-6, and the float rounding of the points, normals and (u, v) ~1e-4 at most. A wrong
// factor (2 pi, a sign, a missing transform, the derivative of the unnormalised normal)
// fails by far more. Also: dpdu and dpdv are tangent (|dot(dpdu, ng)| / |dpdu| < 1e-4),
// independent, and dndu, dndv are orthogonal to ns (derivatives of a unit vector).
// Triangle meshes' (u, v) are per triangle, so the neighbours must hit the same triangle.
#include <catch2/catch.hpp>
#include <sstream>

#include "core/geometry/triangle_mesh.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

using Built = test::AttachedShape;
using test::attach;

test::Hit trace(const Built& b, const Vec3d& o, const Vec3d& d) {
  return test::trace(
      *b.embree, [&](uint32_t) -> const Shape& { return *b.shape; }, Vec3f(o), Vec3f(normalize(d)), 0,
      kCameraRayMask);
}

// One shared non-uniform, sheared affine placement: normals go through its inverse
// transpose, so dndu must too.
const char* kMatrix =
    R"([{"matrix": [1.2, 0.3, 0, 0.2,  -0.1, 0.9, 0.4, -0.3,  0.2, 0, 1.1, 0.5,  0, 0, 0, 1]}])";
Transform matrixTransform() {
  return Transform({1.2, 0.3, 0, 0.2, -0.1, 0.9, 0.4, -0.3, 0.2, 0, 1.1, 0.5, 0, 0, 0, 1});
}

std::string with(const std::string& object, const char* transform) {
  return object.substr(0, object.size() - 1) + R"(, "transform": )" + transform + "}";
}

std::string describe(const Vec3d& v) {
  std::ostringstream s;
  s.precision(9);
  s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}

// The property at the hit of the ray o -> target (world space), with neighbours eps away.
void checkAt(const Built& b, const Vec3d& o, const Vec3d& target, double eps, bool samePrim = false) {
  test::Hit h = trace(b, o, target - o);
  INFO("shape " << b.shape->describe() << ", ray from " << describe(o) << " to " << describe(target));
  REQUIRE(h.hit);
  const SurfaceHit& s = h.s;
  Vec3d p(s.p), ng(s.ng), ns(s.ns), dpdu(s.dpdu), dpdv(s.dpdv), dndu(s.dndu), dndv(s.dndv);
  INFO("p " << describe(p) << " uv (" << s.uv.x << ", " << s.uv.y << ") dpdu " << describe(dpdu) << " dpdv "
            << describe(dpdv) << " dndu " << describe(dndu) << " dndv " << describe(dndv));
  REQUIRE(length(dpdu) > 0);
  REQUIRE(length(dpdv) > 0);
  CHECK(std::abs(dot(dpdu, ng)) / length(dpdu) < 1e-4);
  CHECK(std::abs(dot(dpdv, ng)) / length(dpdv) < 1e-4);
  CHECK(length(cross(dpdu, dpdv)) > 1e-3 * length(dpdu) * length(dpdv));
  CHECK(std::abs(dot(dndu, ns)) <= 1e-4 * length(dndu) + 1e-7);
  CHECK(std::abs(dot(dndv, ns)) <= 1e-4 * length(dndv) + 1e-7);
  Vec3f a, c;
  orthonormalBasis(s.ng, a, c);
  for (Vec3f tf : {a, c, normalize(a + c * 0.5f)}) {
    Vec3d t(tf);
    test::Hit hp = trace(b, o, p + t * eps - o), hm = trace(b, o, p - t * eps - o);
    REQUIRE(hp.hit);
    REQUIRE(hm.hit);
    if (samePrim) {
      REQUIRE(hp.s.primId == s.primId);
      REQUIRE(hm.s.primId == s.primId);
    }
    double du = double(hp.s.uv.x) - double(hm.s.uv.x), dv = double(hp.s.uv.y) - double(hm.s.uv.y);
    REQUIRE(std::abs(du) < 0.25);  // not across a seam of (u, v)
    REQUIRE(std::abs(dv) < 0.25);
    Vec3d dp = Vec3d(hp.s.p) - Vec3d(hm.s.p), dn = Vec3d(hp.s.ns) - Vec3d(hm.s.ns);
    Vec3d predictedP = dpdu * du + dpdv * dv, predictedN = dndu * du + dndv * dv;
    INFO("du " << du << " dv " << dv << " dp " << describe(dp) << " predicted " << describe(predictedP)
               << " dn " << describe(dn) << " predicted " << describe(predictedN));
    REQUIRE(length(dp) > 0.5 * eps);
    CHECK(length(dp - predictedP) <= 1e-3 * length(dp));
    CHECK(length(dn - predictedN) <= 1e-3 * length(dn) + 1e-6);
  }
}

// Object-space ray placed by `toWorld`.
void checkObject(const Built& b, const Transform& toWorld, const Vec3d& o, const Vec3d& target,
                 double eps = 2e-3) {
  checkAt(b, toWorld.point(o), toWorld.point(target), eps);
}

// At the centroids of the given triangles of a mesh-like shape, from outside along the face
// normal, neighbours a twentieth of the triangle's size away (same triangle).
void checkTriangles(const Built& b, std::initializer_list<uint32_t> prims) {
  const TriangleMesh* mesh = b.shape->triangleMesh();
  REQUIRE(mesh);
  for (uint32_t prim : prims) {
    REQUIRE(prim < mesh->triangleCount());
    const uint32_t* tri = mesh->triangle(prim);
    Vec3d p0(mesh->position(tri[0])), p1(mesh->position(tri[1])), p2(mesh->position(tri[2]));
    Vec3d c = (p0 + p1 + p2) / 3.0, n(mesh->faceNormal(prim));
    double size = std::sqrt(length(cross(p1 - p0, p2 - p0)));
    checkAt(b, c + n * 2.0, c, 0.02 * size, true);
  }
}

// A curved two-triangle sheet with per-vertex normals that differ (so ns turns).
const char* kSheet = R"({"type": "mesh", "vertices": [0,0,0, 1,0,0.2, 0,1,0.1, 1,1,0.4],
  "indices": [0,1,2, 1,3,2], "normals": [-0.2,-0.1,1, 0.3,0,1, 0,0.3,1, 0.2,0.25,1])";

}  // namespace

TEST_CASE("SurfaceDerivatives.MeshWithUvs", "[derivatives]") {
  // Skewed, non-axis-aligned (u, v) per vertex: the 2x2 solve, not the edges.
  Built b = attach(std::string(kSheet) + R"(, "uvs": [0,0, 2,0.3, -0.2,1.5, 1.7,1.9]})");
  checkTriangles(b, {0, 1});
  // Under the sheared transform, and mirrored (the mesh swaps two vertices of each triangle).
  checkTriangles(attach(with(std::string(kSheet) + R"(, "uvs": [0,0, 2,0.3, -0.2,1.5, 1.7,1.9]})", kMatrix)),
                 {0, 1});
  checkTriangles(attach(with(std::string(kSheet) + R"(, "uvs": [0,0, 2,0.3, -0.2,1.5, 1.7,1.9]})",
                             R"([{"scale": [1, -1, 1]}])")),
                 {0, 1});
  // Wound against its normals: ns is turned to ng's side, and so are its derivatives.
  std::string reversed = std::string(kSheet) + R"(, "uvs": [0,0, 2,0.3, -0.2,1.5, 1.7,1.9]})";
  reversed.replace(reversed.find("[0,1,2, 1,3,2]"), 14, "[0,2,1, 1,2,3]");
  checkTriangles(attach(reversed), {0, 1});
}

TEST_CASE("SurfaceDerivatives.MeshWithoutUvs", "[derivatives]") {
  // (u, v) are the barycentrics (b1, b2): dpdu = p1 - p0, dpdv = p2 - p0 exactly.
  Built b = attach(std::string(kSheet) + "}");
  checkTriangles(b, {0, 1});
  test::Hit h = trace(b, {0.3, 0.3, 3}, {0, 0, -1});
  REQUIRE(h.hit);
  CHECK(h.s.dpdu == Vec3f(1, 0, 0.2f));
  CHECK(h.s.dpdv == Vec3f(0, 1, 0.1f));
  // A flat mesh (face normals only, all equal) has dndu = dndv = 0 exactly.
  Built flat = attach(R"({"type": "mesh", "vertices": [0,0,0, 1,0,0, 0,1,0], "indices": [0,1,2]})");
  test::Hit f = trace(flat, {0.3, 0.3, 2}, {0, 0, -1});
  REQUIRE(f.hit);
  CHECK(f.s.dndu == Vec3f(0.f));
  CHECK(f.s.dndv == Vec3f(0.f));
  checkTriangles(flat, {0});
}

TEST_CASE("SurfaceDerivatives.MeshDegenerateUvs", "[derivatives]") {
  // All three vertices share one (u, v): an orthonormal frame of ng, scaled by sqrt(2 area).
  Built b = attach(R"({"type": "mesh", "vertices": [0,0,0, 2,0,0, 0,2,0], "indices": [0,1,2],
                       "uvs": [0.5,0.5, 0.5,0.5, 0.5,0.5]})");
  test::Hit h = trace(b, {0.5, 0.5, 2}, {0, 0, -1});
  REQUIRE(h.hit);
  Vec3d du(h.s.dpdu), dv(h.s.dpdv);
  CHECK(length(du) == Approx(2.0).epsilon(1e-6));
  CHECK(length(dv) == Approx(2.0).epsilon(1e-6));
  CHECK(std::abs(dot(du, dv)) < 1e-6);
  CHECK(std::abs(du.z) < 1e-7);
  CHECK(std::abs(dv.z) < 1e-7);
}

TEST_CASE("SurfaceDerivatives.QuadAndBox", "[derivatives]") {
  // A quad's (u, v) run along its edges: dpdu = edge_u, dpdv = edge_v.
  Built quad = attach(R"({"type": "quad", "corner": [-1,0,1], "edge_u": [2,0,0.5], "edge_v": [0.3,0,-2]})");
  test::Hit h = trace(quad, {0, 3, 0}, {0, -1, 0});
  REQUIRE(h.hit);
  CHECK(length(Vec3d(h.s.dpdu) - Vec3d(2, 0, 0.5)) < 1e-6);
  CHECK(length(Vec3d(h.s.dpdv) - Vec3d(0.3, 0, -2)) < 1e-6);
  checkTriangles(quad, {0, 1});
  // Every face of a placed box, through Embree (the box's triangles) and through its Solid
  // view (crossingHit, via a csg union with a far sphere), which must agree.
  const std::string box = R"({"type": "box", "min": [-1,-0.5,-2], "max": [1,0.5,1]})";
  Built b = attach(with(box, kMatrix));
  checkTriangles(b, {0, 3, 4, 6, 9, 10});
  Built csg = attach(std::string(R"({"type": "csg", "op": "union", "left": )") + box +
                     R"(, "right": {"type": "sphere", "center": [9,9,9], "radius": 0.1}, "transform": )" +
                     kMatrix + "}");
  Transform m = matrixTransform();
  Vec3d dirs[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const Vec3d& d : dirs) {
    Vec3d inside(0.2 + 0.1 * d.y, -0.1 + 0.05 * d.z, -0.4 + 0.1 * d.x);
    checkObject(csg, m, inside + d * 5.0, inside);
    checkObject(b, m, inside + d * 5.0, inside);
    test::Hit viaMesh = trace(b, m.point(inside + d * 5.0), m.vector(-d));
    test::Hit viaSolid = trace(csg, m.point(inside + d * 5.0), m.vector(-d));
    REQUIRE(viaMesh.hit);
    REQUIRE(viaSolid.hit);
    CHECK(length(Vec3d(viaMesh.s.dpdu) - Vec3d(viaSolid.s.dpdu)) < 1e-5 * length(Vec3d(viaMesh.s.dpdu)));
    CHECK(length(Vec3d(viaMesh.s.dpdv) - Vec3d(viaSolid.s.dpdv)) < 1e-5 * length(Vec3d(viaMesh.s.dpdv)));
  }
}

TEST_CASE("SurfaceDerivatives.Sphere", "[derivatives]") {
  Built plain = attach(R"({"type": "sphere", "center": [0.5, 0.2, -0.3], "radius": 0.8})");
  Vec3d c(0.5, 0.2, -0.3);
  for (Vec3d dir :
       {Vec3d(-0.3, 0.4, 0.8), Vec3d(0.6, -0.7, -0.2), Vec3d(-0.5, 0.85, -0.3), Vec3d(0.1, -0.2, 0.9)})
    checkAt(plain, c + normalize(dir) * 3.0, c, 2e-3);
  // The analytic values at the equator's u = 1/4 (object direction (0, 0, -1)):
  // dpdu = 2 pi r (-1, 0, 0), dpdv = pi r (0, 1, 0), dndu = dpdu / r.
  test::Hit h = trace(plain, c + Vec3d(0, 0, -3), {0, 0, 1});
  REQUIRE(h.hit);
  CHECK(h.s.uv.x == Approx(0.25));
  CHECK(length(Vec3d(h.s.dpdu) - Vec3d(-2 * M_PI * 0.8, 0, 0)) < 1e-5);
  CHECK(length(Vec3d(h.s.dpdv) - Vec3d(0, M_PI * 0.8, 0)) < 1e-5);
  CHECK(length(Vec3d(h.s.dndu) - Vec3d(-2 * M_PI, 0, 0)) < 1e-5);
  // Placed by a rotation, a uniform scale and a translation.
  Built placed = attach(R"({"type": "sphere", "center": [0.1, 0, 0.2], "radius": 0.6,
      "transform": [{"scale": 1.5}, {"rotate": [1, 2, 3, 40]}, {"translate": [1, -2, 0.5]}]})");
  Transform t = Transform::translate({1, -2, 0.5}) * Transform::rotate({1, 2, 3}, 40) *
                Transform::scale({1.5, 1.5, 1.5});
  Vec3d oc(0.1, 0, 0.2);
  for (Vec3d dir : {Vec3d(-0.3, 0.4, 0.8), Vec3d(0.6, -0.7, -0.2), Vec3d(-0.5, 0.85, -0.3)})
    checkObject(placed, t, oc + normalize(dir) * 3.0, oc);
}

TEST_CASE("SurfaceDerivatives.Quadrics", "[derivatives]") {
  Transform m = matrixTransform();
  auto run = [&](const std::string& object, const Vec3d& o, const Vec3d& target) {
    Built b = attach(with(object, kMatrix));
    checkObject(b, m, o, target);
    Built plain = attach(object);
    checkObject(plain, Transform(), o, target);
  };
  double c110 = std::cos(110 * M_PI / 180), s110 = std::sin(110 * M_PI / 180);
  // Each kind from outside towards a generic point: azimuth about 100-120 degrees (the
  // seam of u is at 0), away from poles, the axis and the bounds.
  run(R"({"type": "quadric", "kind": "ellipsoid", "a": 1, "b": 0.7, "c": 0.5})", {3 * c110, 2.1 * s110, 0.9},
      {0, 0, 0.1});
  run(R"({"type": "quadric", "kind": "cylinder", "a": 1, "b": 0.8, "bounds": {"min": [-1.1,-1.1,-1], "max": [1.1,1.1,1]}})",
      {3 * c110, 2.4 * s110, 0.8}, {0, 0, 0.3});
  run(R"({"type": "quadric", "kind": "cone", "c": 1.3, "bounds": {"min": [-2,-2,0.2], "max": [2,2,1.5]}})",
      {3 * c110, 3 * s110, -0.6}, {0, 0, 0.9});
  run(R"({"type": "quadric", "kind": "paraboloid", "a": 0.9, "bounds": {"min": [-1.5,-1.5,-2], "max": [1.5,1.5,0.1]}})",
      {2 * c110, 2 * s110, 1.5}, {0.4 * c110, 0.4 * s110, -0.2});
  run(R"({"type": "quadric", "kind": "hyperbolic_paraboloid", "b": 1.2, "bounds": {"min": [-1,-1,-2], "max": [1,1,2]}})",
      {0.4, -0.2, 3}, {0.3, -0.4, 0});
  run(R"({"type": "quadric", "kind": "hyperboloid1", "c": 0.8, "bounds": {"min": [-3,-3,-1], "max": [3,3,1]}})",
      {4 * c110, 4 * s110, -0.5}, {0, 0, 0.5});
  run(R"({"type": "quadric", "kind": "hyperboloid2", "bounds": {"min": [-3,-3,0.5], "max": [3,3,3]}})",
      {2 * c110, 2 * s110, -1.5}, {0.6 * c110, 0.6 * s110, 1.17});
  // The general form (uv: x and y over the bounds), a tilted ellipsoid seen from above.
  run(R"({"type": "quadric", "coefficients": [1, 2, 1.5, 0.3, 0.2, -0.1, 0.1, 0, 0, -1],
          "bounds": {"min": [-1.5,-1.5,-1.5], "max": [1.5,1.5,1.5]}})",
      {0.2, 0.1, 3}, {0.15, 0.05, 0});
  // A cap of a capped cylinder (uv: the face's other two coordinates), and its side.
  const std::string capped =
      R"({"type": "quadric", "kind": "cylinder", "capped": true, "bounds": {"min": [-1,-1,-1], "max": [1,1,1]}})";
  run(capped, {0.2, 0.3, 3}, {0.25, 0.2, 0});
  run(capped, {3 * c110, 3 * s110, 0.4}, {0, 0, 0.2});
}

TEST_CASE("SurfaceDerivatives.Polygon", "[derivatives]") {
  const std::string l =
      R"({"type": "polygon", "vertices": [[0,0,0], [2,0.3,0], [2,1,0], [1,1,0], [1,2,0], [0,2,0]]})";
  Built plain = attach(l);
  checkObject(plain, Transform(), {0.5, 0.6, 3}, {0.5, 0.5, 0});
  // u along the first edge over the bounding rectangle's side (v along n x u, likewise).
  test::Hit h = trace(plain, {0.5, 0.5, 3}, {0, 0, -1});
  REQUIRE(h.hit);
  CHECK(dot(Vec3d(h.s.dpdu), normalize(Vec3d(2, 0.3, 0))) == Approx(length(Vec3d(h.s.dpdu))).epsilon(1e-6));
  CHECK(h.s.dndu == Vec3f(0.f));
  Built placed = attach(with(l, kMatrix));
  checkObject(placed, matrixTransform(), {1.5, 0.6, 3}, {1.5, 0.5, 0});
  checkObject(placed, matrixTransform(), {0.4, 1.5, -3}, {0.5, 1.5, 0});
}

TEST_CASE("SurfaceDerivatives.TorusAlgebraicImplicit", "[derivatives]") {
  Transform m = matrixTransform();
  // Torus R = 1, r = 0.3: points on the tube at azimuth 100 degrees and tube angles 60,
  // 150, 250 degrees (v = 0 is the outer equator, the seam).
  const std::string torus = R"({"type": "torus", "major_radius": 1, "minor_radius": 0.3})";
  Built t = attach(torus), tm = attach(with(torus, kMatrix));
  double phi = 100 * M_PI / 180;
  for (double tube : {60.0, 150.0, 250.0}) {
    double a = tube * M_PI / 180, rho = 1 + 0.3 * std::cos(a);
    Vec3d p(rho * std::cos(phi), rho * std::sin(phi), 0.3 * std::sin(a));
    Vec3d n(std::cos(a) * std::cos(phi), std::cos(a) * std::sin(phi), std::sin(a));
    checkObject(t, Transform(), p + n * 0.5, p);
    checkObject(tm, m, p + n * 0.5, p);
  }
  // The analytic tangents at azimuth 90 degrees, tube angle 90 (the top circle):
  // dpdu = 2 pi rho (-1, 0, 0) with rho = R, dpdv = 2 pi r (0, -1, 0).
  test::Hit h = trace(t, {0, 1, 2}, {0, 0, -1});
  REQUIRE(h.hit);
  CHECK(length(Vec3d(h.s.dpdu) - Vec3d(-2 * M_PI, 0, 0)) < 1e-5);
  CHECK(length(Vec3d(h.s.dpdv) - Vec3d(0, -2 * M_PI * 0.3, 0)) < 1e-5);

  // algebraic: x^4 + y^4 + z^4 + x^2 y^2 / 2 + 0.3 x y z^2 - 1 (a rounded cube, with mixed
  // terms for every entry of the Hessian), (u, v) the azimuth about the box centre's z axis
  // and the normalised height.
  const std::string quartic = R"({"type": "algebraic", "terms": [[1,4,0,0], [1,0,4,0], [1,0,0,4], [0.5,2,2,0],
      [0.3,1,1,2], [-1,0,0,0]],
      "bounds": {"min": [-1.1,-1.1,-1.1], "max": [1.1,1.1,1.1]}})";
  for (const std::string& object : {quartic, with(quartic, kMatrix)}) {
    Built q = attach(object);
    Transform tr = object == quartic ? Transform() : m;
    checkObject(q, tr, {3 * std::cos(2.0), 3 * std::sin(2.0), 1.2}, {0, 0, 0.3});
    checkObject(q, tr, {3 * std::cos(2.5), 3 * std::sin(2.5), -0.8}, {0, 0, -0.2});
  }
  // implicit: a sphere as a distance; dndu by central differences of the exact gradient.
  Built imp = attach(with(R"({"type": "implicit", "expression": "sqrt(x*x + y*y + z*z) - 1", "lipschitz": 1,
      "bounds": {"min": [-1.1,-1.1,-1.1], "max": [1.1,1.1,1.1]}, "tolerance": 1e-8})",
                          kMatrix));
  checkObject(imp, m, {3 * std::cos(2.0), 3 * std::sin(2.0), 1.2}, {0, 0, 0.3});
  checkObject(imp, m, {3 * std::cos(1.2), 3 * std::sin(1.2), -0.7}, {0, 0, -0.2});
}

TEST_CASE("SurfaceDerivatives.BezierPatch", "[derivatives]") {
  // A bumpy patch over [-1, 1]^2: control heights vary in both directions.
  Json patch = Json::array();
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i)
      patch.push_back({-1 + 2 * i / 3.0 + 0.1 * j, -1 + 2 * j / 3.0,
                       0.4 * std::sin(1.3 * i + 0.7 * j) - 0.2 * i * j / 9.0});
  Json object = {{"type", "bezier_patch"}, {"patches", Json::array({patch})}};
  Built b = attach(object.dump());
  for (Vec3d xy : {Vec3d(0.1, 0.2, 0), Vec3d(-0.5, 0.4, 0), Vec3d(0.6, -0.6, 0)})
    checkAt(b, xy + Vec3d(0.1, -0.1, 4), xy, 2e-3);
  Json placed = object;
  placed["transform"] = Json::parse(kMatrix);
  Built bm = attach(placed.dump());
  Transform m = matrixTransform();
  for (Vec3d xy : {Vec3d(0.1, 0.2, 0), Vec3d(-0.5, 0.4, 0)}) checkObject(bm, m, xy + Vec3d(0.1, -0.1, 4), xy);
}

TEST_CASE("SurfaceDerivatives.Subdiv", "[derivatives]") {
  // The Catmull-Clark cube, tessellated: (u, v) are each triangle's barycentrics, ns the
  // interpolated limit normals.
  const char* cube = R"({"type": "subdiv", "tessellation_rate": 6,
      "vertices": [[-1,-1,-1], [1,-1,-1], [-1,1,-1], [1,1,-1], [-1,-1,1], [1,-1,1], [-1,1,1], [1,1,1]],
      "faces": [[0,2,3,1], [4,5,7,6], [0,1,5,4], [2,6,7,3], [0,4,6,2], [1,3,7,5]]})";
  Built b = attach(cube);
  size_t n = b.shape->triangleMesh()->triangleCount();
  checkTriangles(b, {0, uint32_t(n / 7), uint32_t(n / 3), uint32_t(n / 2), uint32_t(n - 1)});
}

TEST_CASE("SurfaceDerivatives.CsgPassesItsOperandsThrough", "[derivatives]") {
  // An ellipsoid quadric and a sphere under the csg's sheared transform (the normal's
  // derivative through the inverse transpose), and the inside of a difference's right
  // operand (normals reversed: their derivatives too).
  Transform m = matrixTransform();
  Built u = attach(std::string(R"({"type": "csg", "op": "union",
      "left": {"type": "quadric", "kind": "ellipsoid", "a": 1, "b": 0.7, "c": 0.5},
      "right": {"type": "sphere", "center": [3, 0, 0], "radius": 0.8}, "transform": )") +
                   kMatrix + "}");
  checkObject(u, m, {3 * std::cos(2.0), 2.1 * std::sin(2.0), 0.9}, {0, 0, 0.1});
  checkObject(u, m, {3 - 1.5, 1.2, 2}, {3, 0, 0});
  Built d = attach(std::string(R"({"type": "csg", "op": "difference",
      "left": {"type": "box", "min": [-1,-1,-1], "max": [1,1,1]},
      "right": {"type": "sphere", "center": [0, 0, 1], "radius": 0.7}, "transform": )") +
                   kMatrix + "}");
  // Down into the scoop: the sphere's inside, from above the box's top face.
  checkObject(d, m, {0.2, -0.1, 3}, {0.2, -0.15, 0.6});
  checkObject(d, m, {-0.3, 0.2, 3}, {-0.35, 0.2, 0.6});
}

TEST_CASE("SurfaceDerivatives.FallbackFrames", "[derivatives]") {
  // Where (u, v) is singular the tangents are a frame: non-zero, tangent, independent.
  auto frame = [](const Built& b, Vec3d o, Vec3d d) {
    test::Hit h = trace(b, o, d);
    INFO(b.shape->describe());
    REQUIRE(h.hit);
    Vec3d du(h.s.dpdu), dv(h.s.dpdv), ng(h.s.ng);
    REQUIRE(length(du) > 0);
    REQUIRE(length(dv) > 0);
    CHECK(std::abs(dot(du, ng)) < 1e-4 * length(du));
    CHECK(std::abs(dot(dv, ng)) < 1e-4 * length(dv));
    CHECK(length(cross(du, dv)) > 0.5 * length(du) * length(dv));
  };
  frame(attach(R"({"type": "sphere"})"), {0, 3, 0}, {0, -1, 0});  // the north pole
  frame(attach(R"({"type": "sphere"})"), {0, -3, 0}, {0, 1, 0});  // the south pole
  frame(attach(R"({"type": "quadric", "kind": "ellipsoid", "c": 0.5})"), {0, 0, 3}, {0, 0, -1});
  frame(attach(R"({"type": "quadric", "kind": "paraboloid", "bounds": {"min": [-1,-1,-1], "max": [1,1,1]}})"),
        {0, 0, 3}, {0, 0, -1});  // the vertex, on the azimuth's axis
  frame(attach(R"({"type": "algebraic", "terms": [[1,2,0,0], [1,0,2,0], [1,0,0,2], [-1,0,0,0]],
                   "bounds": {"min": [-1.1,-1.1,-1.1], "max": [1.1,1.1,1.1]}})"),
        {0, 0, 3}, {0, 0, -1});
}
