// The accel plugin's accelerators (bvh, octree, grid) against a double-precision brute
// force reference, on small scenes and thousands of rays each: random rays from outside
// and from inside the bounds, rays parallel to the axes, rays along cell planes and
// through cell corners (the grid and octree configurations with explicit bounds have
// their planes at multiples of 0.5 in [-2, 2]^3), rays aimed at vertices and edges,
// segments, and every ray mask. Embree is compared the same way; where it differs, and
// where it misses a closed mesh from inside, is counted and printed (not required).
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "core/error.h"
#include "core/geometry/triangle_mesh.h"
#include "core/render/renderer.h"
#include "test_helpers.h"

using namespace lancer;

namespace {

using Rng = std::mt19937_64;

// ---- scene generation (inline JSON meshes) ---------------------------------------------

struct MeshJ {
  std::vector<Vec3f> p;
  std::vector<uint32_t> idx;
};

Json meshObject(const MeshJ& m, const Json& extra = Json::object()) {
  Json v = Json::array(), i = Json::array();
  for (const Vec3f& q : m.p) v.insert(v.end(), {q.x, q.y, q.z});
  for (uint32_t k : m.idx) i.push_back(k);
  Json o = {{"type", "mesh"}, {"vertices", v}, {"indices", i}};
  for (auto it = extra.begin(); it != extra.end(); ++it) o[it.key()] = it.value();
  return o;
}

Json sphereObject(const Vec3f& c, float r, const Json& extra = Json::object()) {
  Json o = {{"type", "sphere"}, {"center", {c.x, c.y, c.z}}, {"radius", r}};
  for (auto it = extra.begin(); it != extra.end(); ++it) o[it.key()] = it.value();
  return o;
}

// A closed UV sphere with bumps: S segments, 2 S (S - 1) triangles sharing their vertices.
MeshJ bumpySphere(const Vec3f& c, float radius, int S, float bumps) {
  MeshJ m;
  auto r = [&](double th, double ph) { return radius * (1 + bumps * std::sin(5 * th) * std::sin(7 * ph)); };
  auto at = [&](double th, double ph) {
    double rr = r(th, ph);
    return c + Vec3f(float(rr * std::sin(th) * std::cos(ph)), float(rr * std::cos(th)),
                     float(rr * std::sin(th) * std::sin(ph)));
  };
  m.p.push_back(c + Vec3f(0, float(r(0, 0)), 0));
  for (int i = 1; i < S; ++i)
    for (int j = 0; j < S; ++j) m.p.push_back(at(M_PI * i / S, 2 * M_PI * j / S));
  m.p.push_back(c + Vec3f(0, -float(r(M_PI, 0)), 0));
  uint32_t south = uint32_t(m.p.size() - 1);
  auto ring = [S](int i, int j) { return uint32_t(1 + (i - 1) * S + (j % S)); };
  for (int j = 0; j < S; ++j) m.idx.insert(m.idx.end(), {0, ring(1, j + 1), ring(1, j)});
  for (int i = 1; i + 1 < S; ++i)
    for (int j = 0; j < S; ++j) {
      m.idx.insert(m.idx.end(), {ring(i, j), ring(i, j + 1), ring(i + 1, j + 1)});
      m.idx.insert(m.idx.end(), {ring(i, j), ring(i + 1, j + 1), ring(i + 1, j)});
    }
  for (int j = 0; j < S; ++j) m.idx.insert(m.idx.end(), {south, ring(S - 1, j), ring(S - 1, j + 1)});
  return m;
}

float uniform(Rng& rng, float a, float b) {
  return a + (b - a) * float(std::uniform_real_distribution<double>(0, 1)(rng));
}
Vec3f uniformIn(Rng& rng, const Vec3f& lo, const Vec3f& hi) {
  return {uniform(rng, lo.x, hi.x), uniform(rng, lo.y, hi.y), uniform(rng, lo.z, hi.z)};
}
Vec3f unitVector(Rng& rng) {
  double z = 1 - 2 * std::uniform_real_distribution<double>(0, 1)(rng),
         phi = 2 * M_PI * std::uniform_real_distribution<double>(0, 1)(rng);
  double s = std::sqrt(std::max(0.0, 1 - z * z));
  return Vec3f(float(s * std::cos(phi)), float(s * std::sin(phi)), float(z));
}

// Random triangles: sizes from 0.01 to 2, some long and thin, some axis-aligned.
MeshJ soup(Rng& rng, int n, const Vec3f& lo, const Vec3f& hi) {
  MeshJ m;
  for (int k = 0; k < n; ++k) {
    Vec3f a = uniformIn(rng, lo, hi);
    float size = std::exp(uniform(rng, std::log(0.01f), std::log(2.0f)));
    Vec3f b = a + unitVector(rng) * size, c = a + unitVector(rng) * size;
    if (k % 7 == 0) c = a + (b - a) * 0.5f + unitVector(rng) * (size * 0.01f);  // a sliver
    if (k % 11 == 0) b.z = c.z = a.z;                                           // horizontal
    auto clampIn = [&](Vec3f& p) { p = min(max(p, lo), hi); };
    clampIn(b);
    clampIn(c);
    uint32_t base = uint32_t(m.p.size());
    m.p.insert(m.p.end(), {a, b, c});
    m.idx.insert(m.idx.end(), {base, base + 1, base + 2});
  }
  return m;
}

// A flat mesh: an n x n grid of quads in the plane z = 0.25.
MeshJ flatGrid(int n, float extent) {
  MeshJ m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      m.p.push_back({-extent + 2 * extent * i / n, -extent + 2 * extent * j / n, 0.25f});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      m.idx.insert(m.idx.end(), {a, b, c, a, c, d});
    }
  return m;
}

MeshJ offset(MeshJ m, const Vec3f& o) {
  for (Vec3f& p : m.p) p = p + o;
  return m;
}

struct TestScene {
  std::string name;
  Json json;
  bool inUnitBox = true;  // inside [-2, 2]^3: the configurations with explicit bounds apply
};

Json sceneWith(Json objects) {
  return {{"objects", objects}};
}

std::vector<TestScene> testScenes() {
  std::vector<TestScene> out;
  Rng rng(7);
  {
    Json objs = Json::array();
    objs.push_back(meshObject(bumpySphere({-0.8f, 0.1f, 0.2f}, 0.7f, 14, 0.08f)));
    objs.push_back({{"type", "box"}, {"min", {0.2, -1.5, -0.5}}, {"max", {1.5, -0.5, 1.0}}});
    objs.push_back({{"type", "box"},
                    {"min", {0.2, -0.5, -0.5}},
                    {"max", {1.0, 0.5, 0.5}},
                    {"visible_to_camera", false}});
    objs.push_back(
        {{"type", "quad"}, {"corner", {-1.9, -1.9, -1.9}}, {"edge_u", {3.8, 0, 0}}, {"edge_v", {0, 0, 3.8}}});
    objs.push_back({{"type", "quad"},
                    {"corner", {-1.5, -1.0, 1.5}},
                    {"edge_u", {3.0, 0, 0}},
                    {"edge_v", {0, 2.5, 0}},
                    {"casts_shadows", false}});
    for (int k = 0; k < 20; ++k) {
      Json extra = Json::object();
      if (k % 5 == 1) extra["visible_to_camera"] = false;
      if (k % 5 == 2) extra["casts_shadows"] = false;
      objs.push_back(sphereObject(uniformIn(rng, {-1.5f, -1.5f, -1.5f}, {1.5f, 1.5f, 1.5f}),
                                  uniform(rng, 0.05f, 0.35f), extra));
    }
    out.push_back({"mixed", sceneWith(objs)});
  }
  {
    Json objs = Json::array();
    objs.push_back(meshObject(soup(rng, 400, {-1.9f, -1.9f, -1.9f}, {1.9f, 1.9f, 1.9f})));
    for (int k = 0; k < 30; ++k) {
      Vec3f centre = uniformIn(rng, {-1.7f, -1.7f, -1.7f}, {1.7f, 1.7f, 1.7f});  // in order, not as arguments
      objs.push_back(sphereObject(centre, uniform(rng, 0.01f, 0.2f)));
    }
    out.push_back({"soup", sceneWith(objs)});
  }
  {
    Json objs = Json::array();
    objs.push_back(meshObject(flatGrid(10, 1.5f)));
    out.push_back({"flat", sceneWith(objs)});
  }
  {
    Json objs = Json::array();
    objs.push_back(meshObject({{{-1, -1, 0.3f}, {1.5f, -0.5f, 0.1f}, {0, 1.2f, -0.4f}}, {0, 1, 2}}));
    out.push_back({"single triangle", sceneWith(objs)});
  }
  out.push_back({"single sphere", sceneWith(Json::array({sphereObject({0.1f, -0.2f, 0.3f}, 0.8f)}))});
  out.push_back({"empty", Json::object()});
  {
    // Teapot in a stadium, in miniature: a dense small mesh inside a sparse large ring.
    Json objs = Json::array();
    objs.push_back(meshObject(bumpySphere({0.02f, 0.01f, -0.03f}, 0.06f, 40, 0.1f)));
    MeshJ ring;
    for (int k = 0; k < 24; ++k) {
      double a0 = 2 * M_PI * k / 24, a1 = 2 * M_PI * (k + 1) / 24;
      uint32_t b = uint32_t(ring.p.size());
      ring.p.insert(ring.p.end(), {{float(1.8 * std::cos(a0)), -0.5f, float(1.8 * std::sin(a0))},
                                   {float(1.8 * std::cos(a1)), -0.5f, float(1.8 * std::sin(a1))},
                                   {float(1.9 * std::cos(a1)), 1.0f, float(1.9 * std::sin(a1))},
                                   {float(1.9 * std::cos(a0)), 1.0f, float(1.9 * std::sin(a0))}});
      ring.idx.insert(ring.idx.end(), {b, b + 1, b + 2, b, b + 2, b + 3});
    }
    objs.push_back(meshObject(ring));
    out.push_back({"teapot in a stadium", sceneWith(objs)});
  }
  {
    // Coincident and touching primitives: two copies of a triangle, boxes sharing a face.
    Json objs = Json::array();
    MeshJ t{{{-1, -1, 0}, {1, -1, 0}, {0, 1, 0}}, {0, 1, 2}};
    objs.push_back(meshObject(t));
    objs.push_back(meshObject(t));
    objs.push_back({{"type", "box"}, {"min", {-1.5, -1.5, -1.5}}, {"max", {0, 0, -0.5}}});
    objs.push_back({{"type", "box"}, {"min", {0, -1.5, -1.5}}, {"max", {1.5, 0, -0.5}}});
    out.push_back({"coincident", sceneWith(objs)});
  }
  {
    // Far from the origin: the mixed scene's kinds of objects around (1e4, -3e3, 5e3).
    Vec3f o(1e4f, -3e3f, 5e3f);
    Json objs = Json::array();
    objs.push_back(meshObject(offset(bumpySphere({0, 0, 0}, 0.7f, 12, 0.08f), o)));
    objs.push_back(meshObject(offset(soup(rng, 100, {-1, -1, -1}, {1, 1, 1}), o)));
    for (int k = 0; k < 8; ++k) {
      Vec3f centre = o + uniformIn(rng, {-1, -1, -1}, {1, 1, 1});
      objs.push_back(sphereObject(centre, uniform(rng, 0.05f, 0.3f)));
    }
    out.push_back({"far from the origin", sceneWith(objs), false});
  }
  return out;
}

// ---- the accelerators --------------------------------------------------------------------

struct Config {
  std::string json;
  bool unitBoxOnly = false;  // has explicit bounds [-2, 2]^3
  bool required = true;      // false: failures are counted, not required to be zero
};

std::vector<Config> configs() {
  return {
      {R"({"type":"bvh"})"},
      {R"({"type":"bvh","width":2})"},
      {R"({"type":"bvh","bounding_volume":"slabs"})"},
      {R"({"type":"bvh","bounding_volume":"slabs","width":2,"leaf_size":1})"},
      {R"({"type":"bvh","leaf_size":16,"bins":4})"},
      {R"({"type":"bvh","leaf_size":4,"traversal_cost":1})"},
      {R"({"type":"octree"})"},
      {R"({"type":"octree","traversal":"glassner"})"},
      {R"({"type":"octree","traversal":"parametric","max_per_leaf":1,"max_depth":8})"},
      {R"({"type":"octree","traversal":"glassner","max_per_leaf":1,"max_depth":8})"},
      {R"({"type":"octree","traversal":"parametric","max_per_leaf":2,"bounds":[-2,-2,-2,2,2,2]})", true},
      {R"({"type":"octree","traversal":"glassner","max_per_leaf":2,"bounds":[-2,-2,-2,2,2,2]})", true},
      {R"({"type":"octree","traversal":"glassner","glassner_robust":false,"max_per_leaf":1,"max_depth":8})",
       false, false},
      {R"({"type":"grid"})"},
      {R"({"type":"grid","density":0.5})"},
      {R"({"type":"grid","density":30})"},
      {R"({"type":"grid","resolution":8,"bounds":[-2,-2,-2,2,2,2]})", true},
      {R"({"type":"grid","resolution":[16,1,3]})"},
  };
}

std::unique_ptr<Accelerator> makeAccelerator(const Scene& scene, const std::string& json) {
  auto a = test::build<Accelerator>(TypeCategory::Accelerator, Json::parse(json));
  a->build(scene);
  return a;
}

// ---- the reference -------------------------------------------------------------------------

struct Candidate {
  double t;
  uint32_t geomId, primId;
  // Triangles: the signed distance, in the triangle's plane, from the ray's point to the
  // triangle's boundary (positive inside), and the rounding slack of a float test there.
  // A hit is definite when inside by more than the slack, ambiguous within it.
  double inside, slack;
  bool nearEnd;  // t within rounding of tMin or tMax
  bool definite() const { return inside >= slack && !nearEnd; }
};

double tTolerance(double t, const Ray& ray, double scale) {
  return 1e-5 * std::abs(t) + 1e-6 * scale / length(Vec3d(ray.direction));
}

double segmentDistance(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
  Vec3d ab = b - a;
  double l2 = dot(ab, ab), s = l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return length(p - (a + ab * s));
}

// Every primitive the ray may hit, in double: triangles by their plane and the in-plane
// distance to their edges, user geometry through its own intersect().
std::vector<Candidate> candidates(const Scene& scene, const Ray& ray, double scale) {
  std::vector<Candidate> out;
  Vec3d o(ray.origin), d(ray.direction);
  for (uint32_t g = 0; g < scene.objects.size(); ++g) {
    const SceneObject& obj = scene.objects[g];
    uint32_t mask = kSecondaryRayMask | (obj.visibleToCamera ? kCameraRayMask : 0u) |
                    (obj.castsShadows ? kShadowRayMask : 0u);
    if (!(mask & ray.mask)) continue;
    if (const TriangleMesh* m = obj.shape->triangleMesh()) {
      for (uint32_t k = 0; k < m->triangleCount(); ++k) {
        const uint32_t* tri = m->triangle(k);
        Vec3d p[3] = {Vec3d(m->position(tri[0])), Vec3d(m->position(tri[1])), Vec3d(m->position(tri[2]))};
        Vec3d n = cross(p[1] - p[0], p[2] - p[0]);
        double nn = length(n), dn = dot(n, d);
        if (nn == 0 || dn == 0) continue;
        double t = dot(n, p[0] - o) / dn;
        double tol = tTolerance(t, ray, scale);
        if (!(t > ray.tMin - tol && t < ray.tMax + tol)) continue;
        bool nearEnd = !(t > ray.tMin + tol && t < ray.tMax - tol);
        Vec3d P = o + d * t;
        double inside = INFINITY, outside = INFINITY;
        bool in = true;
        for (int e = 0; e < 3; ++e) {
          const Vec3d &a = p[e], &b = p[(e + 1) % 3];
          double len = length(b - a);
          double sd = len > 0 ? dot(cross(b - a, P - a), n) / (nn * len) : 0;
          inside = std::min(inside, sd);
          if (sd < 0) in = false;
          outside = std::min(outside, segmentDistance(P, a, b));
        }
        double signedDistance = in ? inside : -outside;
        double size = std::max(length(p[1] - p[0]), std::max(length(p[2] - p[1]), length(p[0] - p[2])));
        // The float test's error: a few ulps of the vertices relative to the origin, more
        // at grazing angles (the projection along the ray shrinks the triangle).
        double grazing = std::max(1e-3, std::abs(dn) / (nn * length(d)));
        double slack = 4e-6 * (length(P - o) + size) / grazing;
        if (signedDistance < -slack) continue;
        out.push_back({t, g, k, signedDistance, slack, nearEnd});
      }
    } else if (const UserGeometry* u = obj.shape->userGeometry()) {
      for (uint32_t k = 0; k < obj.shape->userPrimitiveCount(); ++k) {
        RayHit h;
        h.t = ray.tMax;
        if (u->intersect(k, ray, h)) out.push_back({double(h.t), g, k, INFINITY, 0, false});
      }
    }
  }
  return out;
}

struct Verdict {
  bool ok = true, ambiguous = false;
};

// Is the accelerator's answer one the reference allows?
Verdict judge(const std::vector<Candidate>& c, const Ray& ray, bool hit, const RayHit& h, double scale) {
  Verdict v;
  // A candidate's t is known up to the rounding of t itself and, at grazing angles, the
  // slack of its in-plane position (an in-plane shift moves t by at most as much).
  double dl = length(Vec3d(ray.direction));
  auto tol = [&](const Candidate& k) { return tTolerance(k.t, ray, scale) + k.slack / dl; };
  double tDefinite = INFINITY, tolDefinite = 0;
  bool anyAmbiguous = false;
  for (const Candidate& k : c) {
    if (k.definite() && k.t < tDefinite) tDefinite = k.t, tolDefinite = tol(k);
    if (!k.definite()) anyAmbiguous = true;
  }
  if (!hit) {
    v.ok = tDefinite == INFINITY;
    v.ambiguous = v.ok && anyAmbiguous;
    return v;
  }
  const Candidate* mine = nullptr;
  for (const Candidate& k : c)
    if (k.geomId == h.geomId && k.primId == h.primId) mine = &k;
  if (!mine) return {false, false};
  v.ok = std::abs(double(h.t) - mine->t) <= tol(*mine) && mine->t <= tDefinite + tolDefinite + tol(*mine);
  // A hit other than the nearest definite one is fine when it is as near (a shared edge).
  v.ambiguous = !mine->definite();
  return v;
}

Verdict judgeOccluded(const std::vector<Candidate>& c, bool occluded) {
  bool definite = false, any = !c.empty();
  for (const Candidate& k : c) definite |= k.definite();
  if (definite) return {occluded, false};
  if (!any) return {!occluded, false};
  return {true, true};
}

// ---- rays ------------------------------------------------------------------------------------

struct SceneBounds {
  Vec3f lo{-1}, hi{1};
  float diag = 2, maxAbs = 1;
};

SceneBounds boundsOf(const Scene& scene) {
  SceneBounds b;
  bool any = false;
  Vec3f lo(INFINITY), hi(-INFINITY);
  for (const SceneObject& o : scene.objects) {
    if (const TriangleMesh* m = o.shape->triangleMesh()) {
      for (uint32_t k = 0; k < m->triangleCount(); ++k)
        for (int j = 0; j < 3; ++j)
          lo = min(lo, m->position(m->triangle(k)[j])), hi = max(hi, m->position(m->triangle(k)[j]));
      any = true;
    } else if (const UserGeometry* u = o.shape->userGeometry()) {
      Vec3f l, h;
      u->bounds(0, l, h);
      lo = min(lo, l);
      hi = max(hi, h);
      any = true;
    }
  }
  if (any) b.lo = lo, b.hi = hi;
  b.diag = std::max(1e-3f, length(b.hi - b.lo));
  b.maxAbs = std::max(maxComponent(abs(b.lo)), maxComponent(abs(b.hi)));
  return b;
}

std::vector<Ray> makeRays(const Scene& scene, Rng& rng, int perKind) {
  SceneBounds b = boundsOf(scene);
  Vec3f c = (b.lo + b.hi) * 0.5f, pad = Vec3f(0.1f * b.diag);
  std::vector<Vec3f> points;  // vertices and points on edges
  std::vector<std::array<Vec3f, 3>> triangles;
  for (const SceneObject& o : scene.objects)
    if (const TriangleMesh* m = o.shape->triangleMesh())
      for (uint32_t k = 0; k < m->triangleCount() && points.size() < 4000; ++k) {
        const uint32_t* t = m->triangle(k);
        Vec3f p0 = m->position(t[0]), p1 = m->position(t[1]);
        points.push_back(p0);
        points.push_back(p0 + (p1 - p0) * 0.5f);
        points.push_back(p0 + (p1 - p0) * uniform(rng, 0, 1));
        triangles.push_back({p0, p1, m->position(t[2])});
      }
  const uint32_t masks[] = {kCameraRayMask, kShadowRayMask, kSecondaryRayMask,
                            kCameraRayMask | kShadowRayMask, 0xffffffffu};
  std::vector<Ray> rays;
  auto add = [&](Vec3f o, Vec3f d) {
    Ray r;
    r.origin = o;
    r.direction = d;
    r.mask = masks[rng() % 5];
    uint64_t kind = rng() % 10;
    if (kind == 0) r.tMax = uniform(rng, 0.1f, 3.0f) * b.diag / std::max(1e-6f, length(d));  // a segment
    if (kind == 1) r.tMin = uniform(rng, 0.0f, 0.5f) * b.diag / std::max(1e-6f, length(d));  // starts later
    if (isValidRay(r)) rays.push_back(r);
  };
  for (int k = 0; k < perKind; ++k) {
    // From outside, towards a point in the bounds.
    Vec3f o = c + unitVector(rng) * (1.5f * b.diag);
    add(o, uniformIn(rng, b.lo - pad, b.hi + pad) - o);
    // From inside, in any direction and at any scale.
    Vec3f inside = uniformIn(rng, b.lo, b.hi), direction = unitVector(rng);
    add(inside, direction * std::exp(uniform(rng, -3, 3)));
    // Parallel to an axis (zero components), from inside and from outside.
    int axis = int(rng() % 3);
    Vec3f d(0.f);
    d[axis] = rng() % 2 ? 1.0f : -1.0f;
    Vec3f oi = uniformIn(rng, b.lo - pad, b.hi + pad);
    oi[axis] = d[axis] > 0 ? b.lo[axis] - 0.5f * b.diag : b.hi[axis] + 0.5f * b.diag;
    add(k % 2 ? oi : uniformIn(rng, b.lo, b.hi), d);
    // On the lattice of planes at multiples of 0.5 (cell planes of the configurations with
    // explicit bounds): origins at lattice points or on planes, axis, diagonal or random
    // directions -- rays along cell faces, edges and through cell corners.
    Vec3f lp;
    for (int a = 0; a < 3; ++a) lp[a] = 0.5f * float(int(rng() % 9) - 4);
    if (rng() % 2) lp[int(rng() % 3)] = uniform(rng, -2, 2);
    Vec3f ld;
    switch (rng() % 4) {
      case 0:
        ld = Vec3f(0.f), ld[int(rng() % 3)] = rng() % 2 ? 1.f : -1.f;
        break;
      case 1:
        ld = Vec3f{rng() % 2 ? 1.f : -1.f, rng() % 2 ? 1.f : -1.f, rng() % 2 ? 1.f : -1.f};
        break;
      case 2:
        ld = Vec3f{rng() % 2 ? 1.f : -1.f, rng() % 2 ? 1.f : -1.f, 0.f};
        break;
      default:
        ld = unitVector(rng);
    }
    add(lp, ld);
    // Grazing: nearly in the plane of a triangle (1e-2 to 1e-3 rad), at a point well
    // inside it, from up to two diagonals away.
    if (!triangles.empty()) {
      const auto& t = triangles[rng() % triangles.size()];
      Vec3f n = cross(t[1] - t[0], t[2] - t[0]);
      if (length(n) > 0) {
        n = normalize(n);
        float b1 = uniform(rng, 0.2f, 0.6f), b2 = uniform(rng, 0.2f, 0.8f - b1);
        Vec3f target = t[0] + (t[1] - t[0]) * b1 + (t[2] - t[0]) * b2;
        Vec3f inPlane = unitVector(rng);
        inPlane = inPlane - n * dot(inPlane, n);
        if (length(inPlane) > 0.1f) {
          float tilt = std::exp(uniform(rng, std::log(1e-3f), std::log(1e-2f)));
          Vec3f d = normalize(inPlane) + n * (tilt * (rng() % 2 ? 1.f : -1.f));
          add(target - d * (uniform(rng, 0.1f, 2.0f) * b.diag), d);
        }
      }
    }
    // Aimed exactly at a vertex or at a point of an edge.
    if (!points.empty()) {
      Vec3f target = points[rng() % points.size()];
      Vec3f from = rng() % 2 ? c + unitVector(rng) * (1.5f * b.diag) : uniformIn(rng, b.lo, b.hi);
      add(from, target - from);
    }
  }
  return rays;
}

struct Tally {
  size_t rays = 0, failures = 0, ambiguous = 0, occludedFailures = 0;
  std::string firstFailure;
};

std::string rayText(const Ray& r) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "o (%.9g, %.9g, %.9g) d (%.9g, %.9g, %.9g) t (%.9g, %.9g) mask %u",
                r.origin.x, r.origin.y, r.origin.z, r.direction.x, r.direction.y, r.direction.z, r.tMin,
                r.tMax, r.mask);
  return buf;
}

void compare(const Scene& scene, const Accelerator& accel, const std::vector<Ray>& rays,
             const std::vector<std::vector<Candidate>>& ref, Tally& tally) {
  SceneBounds b = boundsOf(scene);
  double scale = b.diag + b.maxAbs;
  for (size_t i = 0; i < rays.size(); ++i) {
    RayHit h;
    bool hit = accel.intersect(rays[i], h);
    Verdict v = judge(ref[i], rays[i], hit, h, scale);
    Verdict vo = judgeOccluded(ref[i], accel.occluded(rays[i]));
    ++tally.rays;
    tally.ambiguous += v.ambiguous;
    if (!v.ok) {
      ++tally.failures;
      if (tally.firstFailure.empty()) {
        tally.firstFailure =
            rayText(rays[i]) + (hit ? " hit " + std::to_string(h.geomId) + "/" + std::to_string(h.primId) +
                                          " t " + std::to_string(h.t)
                                    : " miss");
        for (const Candidate& c : ref[i])
          tally.firstFailure += "; reference " + std::to_string(c.geomId) + "/" + std::to_string(c.primId) +
                                " t " + std::to_string(c.t) + " inside " + std::to_string(c.inside) +
                                " slack " + std::to_string(c.slack);
      }
    }
    if (!vo.ok) ++tally.occludedFailures;
  }
}

}  // namespace

TEST_CASE("Accel.MatchesBruteForceReference") {
  std::map<std::string, Tally> embreeTallies;
  std::map<std::string, size_t> optionalFailures;
  for (const TestScene& ts : testScenes()) {
    auto scene = loadSceneJson(ts.json, "test " + ts.name, LANCER_SOURCE_DIR);
    Rng rng(1234);
    std::vector<Ray> rays = makeRays(*scene, rng, 400);
    std::vector<std::vector<Candidate>> ref(rays.size());
    SceneBounds sb = boundsOf(*scene);
    for (size_t i = 0; i < rays.size(); ++i) ref[i] = candidates(*scene, rays[i], sb.diag + sb.maxAbs);
    for (const Config& c : configs()) {
      if (c.unitBoxOnly && !ts.inUnitBox) continue;
      auto accel = makeAccelerator(*scene, c.json);
      Tally tally;
      compare(*scene, *accel, rays, ref, tally);
      INFO("scene '" << ts.name << "', " << accel->describe() << ": " << tally.rays
                     << " rays, first failure: " << tally.firstFailure);
      if (c.required) {
        CHECK(tally.failures == 0);
        CHECK(tally.occludedFailures == 0);
      } else {
        optionalFailures[ts.name] += tally.failures;
      }
      CHECK(tally.ambiguous * 5 <=
            tally.rays * 2);  // edge cases: a fifth of the rays aim at vertices and edges
    }
    Tally e;
    compare(*scene, *scene->embree, rays, ref, e);
    embreeTallies[ts.name] = e;
  }
  std::printf("Accel.MatchesBruteForceReference: Embree (default) against the same reference:\n");
  for (auto& [name, t] : embreeTallies)
    std::printf(
        "  %-22s %zu rays: %zu closest-hit disagreements, %zu any-hit; glassner as in the seed: %zu\n",
        name.c_str(), t.rays, t.failures, t.occludedFailures, optionalFailures[name]);
}

namespace {

const char* kAllAccelerators[] = {
    R"({"type":"bvh"})",
    R"({"type":"bvh","width":2})",
    R"({"type":"bvh","bounding_volume":"slabs"})",
    R"({"type":"bvh","bounding_volume":"slabs","width":2})",
    R"({"type":"octree"})",
    R"({"type":"octree","traversal":"glassner"})",
    R"({"type":"grid"})",
};

}  // namespace

// Rays from inside a closed mesh aimed exactly at its vertices and at points of its edges
// must all hit it: a miss is a crack between triangles. Ours must have none; Embree's
// counts (default and robust mode) are printed.
TEST_CASE("Accel.WatertightAtEdgesAndVertices") {
  struct Case {
    const char* name;
    Vec3f center;
    float radius;
  } cases[] = {{"near the origin", {0, 0, 0}, 1},
               {"at (100, 50, -80)", {100, 50, -80}, 1},
               {"at 1e4, radius 50", {1e4f, 0, 0}, 50}};
  for (const Case& cs : cases) {
    MeshJ m = bumpySphere(cs.center, cs.radius, 32, 0.08f);
    Json objs = Json::array({meshObject(m)});
    auto scene = loadSceneJson(sceneWith(objs), "closed mesh", LANCER_SOURCE_DIR);
    Json robustJson = sceneWith(objs);
    robustJson["accelerator"] = {{"type", "embree"}, {"robust", true}};
    auto robust = loadSceneJson(robustJson, "closed mesh, robust", LANCER_SOURCE_DIR);
    Rng rng(99);
    std::vector<Vec3f> origins{cs.center};
    while (origins.size() < 8) {
      Vec3f direction = unitVector(rng);  // the draws in sequence: not one expression's operands
      origins.push_back(cs.center + direction * (cs.radius * uniform(rng, 0, 0.6f)));
    }
    std::vector<Vec3f> targets(m.p);
    for (size_t t = 0; t < m.idx.size(); t += 3)
      for (int e = 0; e < 3; ++e) {
        Vec3f a = m.p[m.idx[t + e]], b = m.p[m.idx[t + (e + 1) % 3]];
        targets.push_back(a + (b - a) * 0.5f);
        targets.push_back(a + (b - a) * uniform(rng, 0, 1));
      }
    // Kind of each target: 0 a vertex, 1 an edge midpoint, 2 a random point of an edge.
    std::vector<int> kinds(m.p.size(), 0);
    for (size_t k = m.p.size(); k < targets.size(); ++k) kinds.push_back(1 + int((k - m.p.size()) % 2));
    std::vector<Ray> rays;
    std::vector<int> rayKind;
    for (const Vec3f& o : origins)
      for (size_t k = 0; k < targets.size(); ++k) {
        Ray r;
        r.origin = o;
        r.direction = targets[k] - o;
        r.mask = kCameraRayMask;
        rays.push_back(r);
        rayKind.push_back(kinds[k]);
      }
    struct Misses {
      size_t byKind[3] = {0, 0, 0}, occluded = 0;
      size_t total() const { return byKind[0] + byKind[1] + byKind[2]; }
    };
    size_t perKind[3] = {0, 0, 0};
    for (int k : rayKind) ++perKind[k];
    auto misses = [&](const Accelerator& a) {
      Misses n;
      for (size_t i = 0; i < rays.size(); ++i) {
        RayHit h;
        if (!a.intersect(rays[i], h)) ++n.byKind[rayKind[i]];
        n.occluded += !a.occluded(rays[i]);
      }
      return n;
    };
    Misses e = misses(*scene->embree), er = misses(*robust->embree);
    std::printf(
        "Accel.WatertightAtEdgesAndVertices, mesh %s (%zu triangles; rays from 8 points inside: %zu at "
        "vertices, "
        "%zu at edge midpoints, %zu at random edge points):\n"
        "  embree:        misses %zu at vertices, %zu at midpoints, %zu at edge points (occluded: %zu)\n"
        "  embree robust: misses %zu at vertices, %zu at midpoints, %zu at edge points (occluded: %zu)\n",
        cs.name, m.idx.size() / 3, perKind[0], perKind[1], perKind[2], e.byKind[0], e.byKind[1], e.byKind[2],
        e.occluded, er.byKind[0], er.byKind[1], er.byKind[2], er.occluded);
    for (const char* json : kAllAccelerators) {
      auto accel = makeAccelerator(*scene, json);
      Misses n = misses(*accel);
      INFO(cs.name << ": " << accel->describe());
      CHECK(n.total() == 0);
      CHECK(n.occluded == 0);
    }
  }
}

// The failures of the seed's L/2 step, and their repairs. (1) A ray that clips the corner
// of a voxel for less than L/2 steps over it: a small triangle there is missed and a
// farther one returned. (2) Far from the origin, with voxels smaller than the rounding of
// the coordinates, P_s + L/2 d rounds back into the voxel just left and the walk stops.
TEST_CASE("Accel.GlassnerStepFailures") {
  // Octree [0, 4]^3, depth 2: voxels of side 1, L / 2 = 0.5. The ray from (0.3, 0.25, 0.5)
  // along (1, 1, 0) leaves voxel [0,1]^3 at (1, 0.95), crosses voxel [1,2]x[0,1]x[0,1] for
  // 0.07 only (up to (1.05, 1)), then enters [1,2]x[1,2]x[0,1].
  Vec3f c(1.025f, 0.975f, 0.5f), f(1.5f, 1.45f, 0.5f);
  MeshJ small{
      {c + Vec3f(-0.003f, 0.003f, -0.003f), c + Vec3f(0.003f, -0.003f, -0.003f), c + Vec3f(0, 0, 0.004f)},
      {0, 1, 2}};
  MeshJ big{{f + Vec3f(-0.2f, 0.2f, -0.2f), f + Vec3f(0.2f, -0.2f, -0.2f), f + Vec3f(0, 0, 0.25f)},
            {0, 1, 2}};
  auto scene = loadSceneJson(sceneWith(Json::array({meshObject(small), meshObject(big)})), "corner",
                             LANCER_SOURCE_DIR);
  Ray ray;
  ray.origin = {0.3f, 0.25f, 0.5f};
  ray.direction = {1, 1, 0};
  const char* octree = R"({"type":"octree","max_depth":2,"max_per_leaf":1,"bounds":[0,0,0,4,4,4])";
  auto traced = [&](const std::string& extra) {
    auto a = makeAccelerator(*scene, std::string(octree) + extra + "}");
    RayHit h;
    REQUIRE(a->intersect(ray, h));
    return h.geomId;
  };
  REQUIRE(traced(R"(,"traversal":"glassner","glassner_robust":false)") ==
          1u);                                          // stepped over: the far triangle
  REQUIRE(traced(R"(,"traversal":"glassner")") == 0u);  // bisected back: the small one
  REQUIRE(traced(R"(,"traversal":"parametric")") == 0u);
  REQUIRE(scene->embree->intersect(ray, *std::make_unique<RayHit>()));

  // Far from the origin: coordinates near 1e4 round to 2^-10 (about 0.001). A dense
  // cluster of small triangles in a root of side 2 makes voxels of 2^-11 there.
  Rng rng(5);
  Vec3f o(1e4f, 0, 0), cluster = o + Vec3f(0.3f, 0.2f, 0.1f);
  MeshJ m = soup(rng, 300, cluster - Vec3f(0.01f), cluster + Vec3f(0.01f));
  MeshJ corners{{o - Vec3f(1), o - Vec3f(1) + Vec3f(0.01f, 0, 0), o - Vec3f(1) + Vec3f(0, 0.01f, 0),
                 o + Vec3f(1), o + Vec3f(1) - Vec3f(0.01f, 0, 0), o + Vec3f(1) - Vec3f(0, 0.01f, 0)},
                {0, 1, 2, 3, 4, 5}};
  Json objs = Json::array({meshObject(m), meshObject(corners)});
  auto far = loadSceneJson(sceneWith(objs), "far", LANCER_SOURCE_DIR);
  std::vector<Ray> rays;
  for (int k = 0; k < 1000; ++k) {
    Ray r;
    r.origin = o + uniformIn(rng, {-1, -1, -1}, {1, 1, 1});
    r.direction = uniformIn(rng, cluster - Vec3f(0.01f), cluster + Vec3f(0.01f)) - r.origin;
    rays.push_back(r);
  }
  SceneBounds sb = boundsOf(*far);
  std::vector<std::vector<Candidate>> ref(rays.size());
  for (size_t i = 0; i < rays.size(); ++i) ref[i] = candidates(*far, rays[i], sb.diag + sb.maxAbs);
  auto failures = [&](const char* json) {
    auto a = makeAccelerator(*far, json);
    Tally t;
    compare(*far, *a, rays, ref, t);
    return std::make_pair(t.failures, a->describe());
  };
  auto seed = failures(
      R"({"type":"octree","traversal":"glassner","glassner_robust":false,"max_per_leaf":2,"max_depth":12})");
  auto repaired = failures(R"({"type":"octree","traversal":"glassner","max_per_leaf":2,"max_depth":12})");
  auto parametric = failures(R"({"type":"octree","traversal":"parametric","max_per_leaf":2,"max_depth":12})");
  std::printf(
      "Accel.GlassnerStepFailures, 1000 rays at a cluster of small triangles at 1e4:\n  %s: %zu wrong\n  %s: "
      "%zu wrong\n  %s: %zu wrong\n",
      seed.second.c_str(), seed.first, repaired.second.c_str(), repaired.first, parametric.second.c_str(),
      parametric.first);
  CHECK(seed.first > 0);
  CHECK(repaired.first == 0);
  CHECK(parametric.first == 0);
}

// The early exit of the grid: a hit counts only if it lies inside the current cell.
TEST_CASE("Accel.GridEarlyExitOnlyInsideTheCell") {
  // A long triangle nearly parallel to the ray lies in every cell the ray visits from
  // the first one on and is hit at x = 0.9; a small triangle at x = 0.3 is nearer. Cells
  // of 0.5 in [-2, 2]^3 (the ray runs along the plane z = 0).
  MeshJ tilted{{{-1.9f, -0.5f, 0.2f}, {-1.9f, 0.5f, 0.2f}, {1.9f, 0, 0.2f - 3.8f * (0.2f / 2.8f)}},
               {0, 1, 2}};
  MeshJ small{{{0.3f, -0.1f, -0.1f}, {0.3f, 0.3f, -0.1f}, {0.3f, 0.1f, 0.4f}}, {0, 1, 2}};
  auto scene = loadSceneJson(sceneWith(Json::array({meshObject(tilted), meshObject(small)})), "early exit",
                             LANCER_SOURCE_DIR);
  Ray ray;
  ray.origin = {-1.95f, 0.05f, 0.0f};
  ray.direction = {1, 0, 0};
  RayHit ref;
  REQUIRE(scene->embree->intersect(ray, ref));
  REQUIRE(ref.geomId == 1u);
  for (const char* json :
       {R"({"type":"grid","resolution":8,"bounds":[-2,-2,-2,2,2,2]})",
        R"({"type":"grid","resolution":[64,1,1]})", R"({"type":"octree","max_per_leaf":1})",
        R"({"type":"octree","max_per_leaf":1,"traversal":"glassner"})"}) {
    auto a = makeAccelerator(*scene, json);
    RayHit h;
    INFO(a->describe());
    REQUIRE(a->intersect(ray, h));
    CHECK(h.geomId == 1u);
    CHECK(h.t == Approx(ref.t).epsilon(1e-6));
  }
}

TEST_CASE("Accel.EmptyAndSingleAndMasks") {
  auto empty = test::scene(R"({"accelerator":{"type":"bvh"}})");
  Ray r;
  r.direction = {0, 0, -1};
  RayHit h;
  for (const char* json : kAllAccelerators) {
    auto a = makeAccelerator(*empty, json);
    CHECK_FALSE(a->intersect(r, h));
    CHECK_FALSE(a->occluded(r));
  }
  // An object invisible to the camera in front of one that casts no shadow.
  auto scene = test::scene(R"({"objects":[
      {"type":"sphere","center":[0,0,-3],"radius":1,"visible_to_camera":false},
      {"type":"quad","corner":[-2,-2,-6],"edge_u":[4,0,0],"edge_v":[0,4,0],"casts_shadows":false}]})");
  for (const char* json : kAllAccelerators) {
    auto a = makeAccelerator(*scene, json);
    INFO(a->describe());
    Ray camera = r, shadow = r, secondary = r;
    shadow.mask = kShadowRayMask;
    secondary.mask = kSecondaryRayMask;
    REQUIRE(a->intersect(camera, h));
    CHECK(h.geomId == 1u);  // through the invisible sphere
    CHECK(h.t == Approx(6));
    REQUIRE(a->intersect(shadow, h));
    CHECK(h.geomId == 0u);  // the sphere casts shadows
    REQUIRE(a->intersect(secondary, h));
    CHECK(h.geomId == 0u);
    Ray past = shadow;
    past.origin = {0, 0, -4.5f};
    CHECK_FALSE(a->occluded(past));  // only the quad, which casts no shadow
    past.mask = kCameraRayMask;
    CHECK(a->occluded(past));
    Ray none = r;
    none.mask = 0;
    CHECK_FALSE(a->intersect(none, h));
    // Embree agrees on every one.
    CHECK(scene->embree->occluded(past) == a->occluded(past));
  }
}

TEST_CASE("Accel.Parameters") {
  REQUIRE_THROWS_WITH(test::scene(R"({"accelerator":{"type":"bvh","width":3}})"),
                      "test: accelerator.width: expected 2 or 4, got 3");
  REQUIRE_THROWS_WITH(test::scene(R"({"accelerator":{"type":"bvh","bounding_volume":"sphere"}})"),
                      Catch::StartsWith("test: accelerator.bounding_volume: expected one of"));
  REQUIRE_THROWS_WITH(
      test::scene(R"({"accelerator":{"type":"grid","resolution":[4,4]}})"),
      Catch::StartsWith("test: accelerator.resolution: expected an integer from 1 to 1024 or three of them"));
  REQUIRE_THROWS_WITH(test::scene(R"({"accelerator":{"type":"octree","travesal":"glassner"}})"),
                      "test: accelerator.travesal: unknown key");
  REQUIRE_THROWS_WITH(test::scene(R"({"objects":[{"type":"sphere","center":[5,0,0]}],
                                      "accelerator":{"type":"grid","bounds":[-1,-1,-1,1,1,1]}})"),
                      "grid: bounds do not contain the scene's primitives");
  auto s = test::scene(
      R"({"objects":[{"type":"sphere"}],"accelerator":{"type":"octree","traversal":"glassner"}})");
  REQUIRE(s->accelerator == s->pluginAccelerator.get());
  REQUIRE_THAT(s->accelerator->describe(), Catch::StartsWith("octree (glassner"));
}

// The same image with every accelerator as with Embree. Spheres only: bit for bit (every
// accelerator calls the same user-geometry intersect with the same ray and the same
// current closest t, so t, u, v, ng are identical). With triangles: u, v come from a
// different (watertight) test than Embree's, so hit points differ in the last bits;
// the bound checked is a mean difference below 1e-5 and at most 0.2% of the values
// differing by more than 1e-3 (a shadow or reflection ray that grazes an edge may go
// either way).
TEST_CASE("Accel.RenderSameImageAsEmbree") {
  const char* spheres = R"({
    "film":{"width":48,"height":36,"spp":2},
    "camera":{"type":"perspective","position":[0,1.3,5.5],"look_at":[0,0.9,0],"fov":38},
    "lights":[{"type":"ambient","intensity":0.15},{"type":"point","position":[3,6,4],"intensity":160}],
    "materials":{"glass":{"type":"phong","kd":0,"ks":0.05,"kr":0.05,"kt":0.9,"ior":1.5},
                 "mirror":{"type":"phong","kd":0.05,"ks":0.1,"kr":0.8},"clay":{"type":"phong","kd":0.7}},
    "objects":[{"type":"sphere","center":[0,-1000,0],"radius":1000,"material":"clay"},
               {"type":"sphere","center":[0.45,0.9,1.4],"radius":0.9,"material":"glass"},
               {"type":"sphere","center":[-1.1,1.0,-1.2],"radius":1.0,"material":"mirror"},
               {"type":"sphere","center":[1.6,0.4,-0.5],"radius":0.4,"material":"clay","casts_shadows":false}]})";
  auto base = [&](const std::string& accel) {
    Json j = Json::parse(spheres);
    if (!accel.empty()) j["accelerator"] = Json::parse(accel);
    return loadSceneJson(j, "spheres", LANCER_SOURCE_DIR);
  };
  auto image = [](const RenderScene& s) {
    RenderControl c;
    return render(s, {0, 2}, c).film.resolve(2, s.film.aovs).pixels;
  };
  std::vector<float> reference = image(*base(""));
  for (const char* json : kAllAccelerators) {
    INFO(json);
    CHECK(image(*base(json)) == reference);
  }
  std::vector<std::string> small{"film.width=64", "film.height=48", "film.spp=2"};
  auto whitted = loadSceneFile(LANCER_SOURCE_DIR "/scenes/whitted.json", small);
  std::vector<float> ref2 = image(*whitted);
  for (const char* json : kAllAccelerators) {
    std::vector<std::string> o = small;
    o.push_back(std::string("accelerator=") + json);
    auto s = loadSceneFile(LANCER_SOURCE_DIR "/scenes/whitted.json", o);
    std::vector<float> img = image(*s);
    REQUIRE(img.size() == ref2.size());
    double sum = 0;
    size_t big = 0;
    for (size_t i = 0; i < img.size(); ++i) {
      double d = std::abs(double(img[i]) - ref2[i]);
      sum += d;
      big += d > 1e-3;
    }
    INFO(json << ": mean difference " << sum / img.size() << ", " << big << " of " << img.size()
              << " values differ by > 1e-3");
    std::printf(
        "Accel.RenderSameImageAsEmbree, whitted.json 64x48: %s: mean |difference| %.2g, %zu of %zu values "
        "differ by > 1e-3\n",
        json, sum / img.size(), big, img.size());
    CHECK(sum / img.size() < 1e-5);
    CHECK(big * 500 <= img.size());
  }
}

// A hair strip seen almost edge-on (its normal 1/2000 rad from the view plane) 4.35 away:
// pbrt-v3's bound on the error of t alone (dT = 5.1 > t here) would reject this hit
// though the ray passes 3e-4 inside the triangle; all three vertices lie ahead of the
// origin, so t > 0 is certain and the hit is kept.
TEST_CASE("Accel.GrazingHitsAreKept") {
  MeshJ strip{{{1.13872755f, 0.498371989f, 0.295503348f},
               {1.22118831f, 0.42023623f, 0.320874602f},
               {1.22217822f, 0.420274973f, 0.316999167f}},
              {0, 1, 2}};
  auto scene = loadSceneJson(sceneWith(Json::array({meshObject(strip)})), "strip", LANCER_SOURCE_DIR);
  Ray ray;
  ray.origin = {0, 0.5f, 4.5f};
  ray.direction = {0.279230416f, -0.0171755925f, -0.96007055f};
  RayHit e;
  REQUIRE(scene->embree->intersect(ray, e));
  for (const char* json : kAllAccelerators) {
    auto a = makeAccelerator(*scene, json);
    RayHit h;
    INFO(json);
    REQUIRE(a->intersect(ray, h));
    CHECK(h.t == Approx(4.35492322).epsilon(1e-5));
    CHECK(a->occluded(ray));
  }
}

// The plugin accelerators refuse, in one line naming the file, the object's JSON path and
// its shape, a scene holding curves or instances. Control: the same accelerators load the
// scene without them, and Embree loads the scene with them.
// (The test_curves plugin is found through the plugin path test_curves.cpp sets up.)
TEST_CASE("Accel.RefusesWhatItCannotTrace") {
  auto load = [](const Json& json) { return loadSceneJson(json, "test", LANCER_SOURCE_DIR); };
  const char* curve =
      R"({"type": "test_curves", "basis": "bezier", "points": [-1, 0, 0, -0.3, 0.5, 0, 0.3, -0.5, 0, 1, 0, 0]})";
  for (const char* accelerator : {"bvh", "octree", "grid"}) {
    INFO(accelerator);
    Json withCurve = Json::parse(std::string(R"({"accelerator": {"type": ")") + accelerator + R"("},
      "objects": [{"type": "sphere"}, {"type": "quad", "corner": [0,0,0], "edge_u": [1,0,0], "edge_v": [0,1,0]}, )" +
                                 curve + "]}");
    REQUIRE_THROWS_WITH(load(withCurve),
                        std::string("test: objects[2]: the '") + accelerator +
                            "' accelerator cannot trace 'test_curves' (curves: 1 round bezier segment); "
                            "use \"accelerator\": {\"type\": \"embree\"}");
    Json withInstance = Json::parse(std::string(R"({"accelerator": {"type": ")") + accelerator + R"("},
      "prototypes": {"tree": [{"type": "sphere"}]},
      "objects": [{"type": "sphere"}, {"name": "oak", "type": "instance", "prototype": "tree"}]})");
    REQUIRE_THROWS_WITH(load(withInstance),
                        std::string("test: objects[1]: the '") + accelerator +
                            "' accelerator cannot trace 'instance' (instance of prototype 'tree', "
                            "1 object); use \"accelerator\": {\"type\": \"embree\"}");
    // Controls.
    withCurve["objects"].erase(2);
    REQUIRE_NOTHROW(load(withCurve));
    withInstance["objects"].erase(1);
    REQUIRE_NOTHROW(load(withInstance));
  }
  REQUIRE_NOTHROW(
      load(Json::parse(std::string(R"({"accelerator": {"type": "embree"}, "objects": [)") + curve + "]}")));
}
