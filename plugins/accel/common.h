// What the three accelerators of the "accel" plugin share: the primitives gathered
// from the Scene (the same triangles and user primitives the engine gives Embree, with
// each object's visibility mask), the watertight ray/triangle test, the per-ray
// precomputation, the closest-hit record, the robust ray/box slab test, the conservative
// triangle/box overlap test of the spatial subdivisions, and the per-ray mailbox.
//
// Numbers: everything is float, "double-checked" where float can decide wrongly:
//  - the triangle test is Woop, Benthin and Wald's watertight test (JCGT 2013): the
//    vertices are translated to the ray origin and sheared so that the ray is +z; the
//    three 2D edge functions U, V, W are computed in float and recomputed in double when
//    one of them is exactly zero (the products of two floats are exact in double, so the
//    sign is then exact). A shared edge is evaluated on the same float inputs by both
//    triangles, so a ray through it is never lost between them.
//  - box (slab) tests take t = (plane - o) / d with one rounding for the subtraction and
//    one for the multiplication by 1/d (pbrt 3.9.2): tFar is enlarged by 1 + 2 gamma(3)
//    so that rounding never culls a box the ray touches. A zero direction component
//    gives 1/d = inf, and a NaN (0 * inf, the ray in the slab plane) is ignored by the
//    order of the min/max operands, as with SSE minps/maxps.
//  - the spatial subdivisions register a primitive in every cell its geometry touches,
//    each cell enlarged by a margin (a few 1e-6 of the scene's size plus some ulps of its
//    coordinates), the overlap being decided in double; the early exit ("a hit counts
//    only if it lies inside the current cell") keeps a tolerance of the same order.
#pragma once
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "core/geometry/embree_scene.h"
#include "core/geometry/ray.h"
#include "core/math/float_error.h"
#include "core/math/vec.h"

namespace lancer {
struct Scene;
class Params;
}  // namespace lancer

namespace lancer::accel {

constexpr float kInf = std::numeric_limits<float>::infinity();

// NaN-ignoring min/max: a NaN candidate leaves the accumulator unchanged (as
// _mm_max_ps(candidate, acc) does).
inline float maxKeep(float acc, float v) {
  return v > acc ? v : acc;
}
inline float minKeep(float acc, float v) {
  return v < acc ? v : acc;
}

struct Box {
  Vec3f lo{kInf}, hi{-kInf};
  void extend(const Vec3f& p) {
    lo = min(lo, p);
    hi = max(hi, p);
  }
  void extend(const Box& b) {
    lo = min(lo, b.lo);
    hi = max(hi, b.hi);
  }
  bool empty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
  Vec3f extent() const { return empty() ? Vec3f(0.f) : hi - lo; }
  Vec3f center() const { return (lo + hi) * 0.5f; }
  // Half the surface area (the SAH only needs ratios).
  float halfArea() const {
    if (empty()) return 0;
    Vec3f e = hi - lo;
    return e.x * e.y + e.y * e.z + e.z * e.x;
  }
};

// One primitive: a triangle (three world-space vertices) or one primitive of a user
// geometry (then the vertices are unused and userByGeom[geomId] answers).
struct Primitive {
  Vec3f p0, p1, p2;
  uint32_t geomId, primId;
  uint16_t mask;  // the object's Embree mask (lancer's masks use bits 0-2)
  uint16_t user;  // 0: triangle, 1: user geometry
  uint64_t key() const { return (uint64_t(geomId) << 32) | primId; }
};
static_assert(sizeof(Primitive) == 48);

// Every primitive of the scene, in (geomId, primId) order, with its bounds.
struct SceneGeometry {
  std::vector<Primitive> prims;
  std::vector<Box> bounds;
  std::vector<const UserGeometry*> userByGeom;  // per object; null for triangle meshes
  Box sceneBounds;
  size_t triangles = 0, userPrimitives = 0;
  float maxAbsCoordinate = 0;  // of the scene bounds
  float diagonal = 0;          // of the scene bounds

  // Refuses (an Error naming the scene file, the object's JSON path and its shape) a
  // scene holding any object that is neither triangles nor user geometry: curves,
  // instances, whatever only Embree can trace. `accelerator` names the type in the message.
  static SceneGeometry gather(const Scene& scene, const char* accelerator);
  // Margin by which cells are enlarged when primitives are registered in them, and the
  // absolute part of the early-exit tolerance (world units).
  float cellMargin() const;
};

// The object mask as the scene loader gives it to Embree.
uint32_t objectMask(bool visibleToCamera, bool castsShadows);

// ---- rays ----------------------------------------------------------------------------

struct RayData {
  Vec3f o, d, inv;  // inv = 1 / d (inf for a zero component)
  float tMin;
  uint32_t mask;
  int sign[3];  // 1 where d < 0 (or d is -0)
  // Watertight test: the axis of largest |d| is kz; shear constants.
  int kx, ky, kz;
  float Sx, Sy, Sz;
  explicit RayData(const Ray& r);
};

// The closest hit so far. prim indexes the accelerator's own primitive array.
struct HitRecord {
  float t;
  uint32_t prim = ~0u;
  uint64_t key = ~0ull;  // (geomId, primId): ties at equal t go to the smaller key
  float u = 0, v = 0;
  Vec3f ng;
  bool found() const { return prim != ~0u; }
};

#define LANCER_ACCEL_INLINE inline __attribute__((always_inline))

// Woop-Benthin-Wald watertight test. On a hit with tMin < t < tMax returns true and
// fills t and Embree's barycentrics (u: weight of p1, v: weight of p2). The operations
// and their order are those of the 4-wide test (intersectTriangles4 in bvh.cpp), so both
// give the same bits.
LANCER_ACCEL_INLINE bool intersectTriangle(const RayData& r, const Vec3f& p0, const Vec3f& p1,
                                           const Vec3f& p2, float tMax, float& tOut, float& uOut,
                                           float& vOut) {
  const float* o = &r.o.x;
  const float *a = &p0.x, *b = &p1.x, *c = &p2.x;
  const int kx = r.kx, ky = r.ky, kz = r.kz;
  const float Akx = a[kx] - o[kx], Aky = a[ky] - o[ky], Akz = a[kz] - o[kz];
  const float Bkx = b[kx] - o[kx], Bky = b[ky] - o[ky], Bkz = b[kz] - o[kz];
  const float Ckx = c[kx] - o[kx], Cky = c[ky] - o[ky], Ckz = c[kz] - o[kz];
  const float Ax = Akx - r.Sx * Akz, Ay = Aky - r.Sy * Akz;
  const float Bx = Bkx - r.Sx * Bkz, By = Bky - r.Sy * Bkz;
  const float Cx = Ckx - r.Sx * Ckz, Cy = Cky - r.Sy * Ckz;
  float U = Cx * By - Cy * Bx;
  float V = Ax * Cy - Ay * Cx;
  float W = Bx * Ay - By * Ax;
  if (U == 0.0f || V == 0.0f || W == 0.0f) {
    // Exact products, one rounding: the sign is the sign of the exact edge function.
    U = float(double(Cx) * double(By) - double(Cy) * double(Bx));
    V = float(double(Ax) * double(Cy) - double(Ay) * double(Cx));
    W = float(double(Bx) * double(Ay) - double(By) * double(Ax));
  }
  if ((U < 0 || V < 0 || W < 0) && (U > 0 || V > 0 || W > 0)) return false;
  const float det = U + V + W;
  if (det == 0.0f) return false;
  const float Az = r.Sz * Akz, Bz = r.Sz * Bkz, Cz = r.Sz * Ckz;
  const float T = U * Az + V * Bz + W * Cz;
  const float rcp = 1.0f / det;
  const float t = T * rcp;
  if (!(t > r.tMin && t < tMax)) return false;
  {
    // T sums products of the (large) sheared coordinates of the vertices: near t = 0 its
    // rounding can make a surface the ray starts on look ahead of it. A hit counts only
    // if t exceeds the bound dT on that error (pbrt-v3, 3.9.6), so that rays spawned with
    // offsetRayOrigin (docs/numerics.md) never re-hit their own triangle -- or if all three
    // vertices lie ahead of the origin (t is a weighted mean of their z, with weights of
    // one sign): dT alone, which grows as det shrinks, would reject real hits on triangles
    // seen edge-on far away (hair strips), and a triangle the ray starts on always has a
    // vertex behind the origin.
    const float maxZ = std::max(std::abs(Az), std::max(std::abs(Bz), std::abs(Cz)));
    const float maxX = std::max(std::abs(Ax), std::max(std::abs(Bx), std::abs(Cx)));
    const float maxY = std::max(std::abs(Ay), std::max(std::abs(By), std::abs(Cy)));
    const float dZ = gamma(3) * maxZ, dX = gamma(5) * (maxX + maxZ), dY = gamma(5) * (maxY + maxZ);
    const float dE = 2 * (gamma(2) * maxX * maxY + dY * maxX + dX * maxY);
    const float maxE = std::max(std::abs(U), std::max(std::abs(V), std::abs(W)));
    const float dT = 3 * (gamma(3) * maxE * maxZ + dE * maxZ + dZ * maxE) * std::abs(rcp);
    if (!(t > dT) && !(std::min(Az, std::min(Bz, Cz)) > dZ)) return false;
  }
  tOut = t;
  uOut = V * rcp;
  vOut = W * rcp;
  return true;
}

// Tests primitive `index` for the closest hit; updates best on a closer hit.
LANCER_ACCEL_INLINE void intersectPrimitive(const RayData& r, const Ray& ray, const Primitive& p,
                                            uint32_t index, const SceneGeometry& g, HitRecord& best) {
  if (!(p.mask & r.mask)) return;
  if (!p.user) {
    float t, u, v;
    // tMax: the next float above best.t, so that an equal t reaches the tie-break.
    float tMax = best.found() ? nextFloatUp(best.t) : best.t;
    if (!intersectTriangle(r, p.p0, p.p1, p.p2, tMax, t, u, v)) return;
    if (t == best.t && p.key() > best.key) return;
    best.t = t;
    best.prim = index;
    best.key = p.key();
    best.u = u;
    best.v = v;
  } else {
    RayHit h;
    h.t = best.t;
    if (!g.userByGeom[p.geomId]->intersect(p.primId, ray, h)) return;
    best.t = h.t;
    best.prim = index;
    best.key = p.key();
    best.u = h.u;
    best.v = h.v;
    best.ng = h.ng;
  }
}

LANCER_ACCEL_INLINE bool occludedPrimitive(const RayData& r, const Ray& ray, const Primitive& p,
                                           const SceneGeometry& g, float tMax) {
  if (!(p.mask & r.mask)) return false;
  if (!p.user) {
    float t, u, v;
    return intersectTriangle(r, p.p0, p.p1, p.p2, tMax, t, u, v);
  }
  return g.userByGeom[p.geomId]->occluded(p.primId, ray);
}

// The RayHit of a closest hit (triangles: ng = cross(p1 - p0, p2 - p0), Embree's).
inline void fillHit(const HitRecord& best, const Primitive& p, RayHit& hit) {
  hit.t = best.t;
  hit.geomId = p.geomId;
  hit.primId = p.primId;
  hit.u = best.u;
  hit.v = best.v;
  hit.ng = p.user ? best.ng : cross(p.p1 - p.p0, p.p2 - p.p0);
}

// Robust ray/box slab test on [tMin, tMax]; returns the (conservative) interval.
inline bool intersectBox(const RayData& r, const Vec3f& lo, const Vec3f& hi, float tMin, float tMax,
                         float& t0, float& t1) {
  float n = tMin, f = tMax;
  for (int a = 0; a < 3; ++a) {
    float nearPlane = r.sign[a] ? hi[a] : lo[a], farPlane = r.sign[a] ? lo[a] : hi[a];
    n = maxKeep(n, (nearPlane - r.o[a]) * r.inv[a]);
    f = minKeep(f, (farPlane - r.o[a]) * r.inv[a]);
  }
  f *= 1 + 2 * gamma(3);
  t0 = n;
  t1 = f;
  return n <= f;
}

// The exit parameter of a ray from a box it is inside (as computed by the cell walks:
// the same arithmetic for the same planes, whatever cell asks).
inline float exitOfBox(const RayData& r, const Vec3f& lo, const Vec3f& hi) {
  float f = kInf;
  for (int a = 0; a < 3; ++a) {
    float farPlane = r.sign[a] ? lo[a] : hi[a];
    f = minKeep(f, (farPlane - r.o[a]) * r.inv[a]);
  }
  return f;
}
inline float entryOfBox(const RayData& r, const Vec3f& lo, const Vec3f& hi) {
  float n = -kInf;
  for (int a = 0; a < 3; ++a) {
    float nearPlane = r.sign[a] ? hi[a] : lo[a];
    n = maxKeep(n, (nearPlane - r.o[a]) * r.inv[a]);
  }
  return n;
}

// ---- spatial subdivisions --------------------------------------------------------------

// Does primitive i touch the box [lo, hi] (already enlarged by the margin)? Triangles:
// the separating-axis test of Akenine-Moeller (2001), in double. User primitives: their
// bounds.
bool primitiveOverlapsBox(const SceneGeometry& g, uint32_t i, const Vec3f& lo, const Vec3f& hi);

// Per-ray mailbox: ray ids in a per-thread array, one stamp per primitive, so that a
// primitive referenced by several cells is tested once per ray. Thread-safe because each
// thread has its own array; each accelerator instance has its own id, so several
// accelerators in one process do not mix stamps.
class Mailbox {
 public:
  // Starts a ray on accelerator `owner` with `count` primitives.
  static Mailbox& begin(uint64_t owner, size_t count);
  // True the first time primitive i is seen by the current ray.
  bool first(uint32_t i) {
    if (stamps_[i] == ray_) return false;
    stamps_[i] = ray_;
    return true;
  }

 private:
  uint64_t owner_ = 0;
  uint32_t ray_ = 0;
  std::vector<uint32_t> stamps_;
};

uint64_t newAcceleratorId();

// The optional "bounds" key of the spatial subdivisions: [x0, y0, z0, x1, y1, z1]. Returns
// false when absent.
bool readBoundsParameter(const Params& p, Box& bounds);

// Tolerances of the early exit of the cell walks, for one ray: a hit at t ends the walk
// in a cell whose exit is tExit when t <= tExit - tol(tExit).
struct ExitTolerance {
  float absolute;  // in t units
  float tol(float tExit) const { return 1e-5f * std::abs(tExit) + absolute; }
};
inline ExitTolerance exitTolerance(const SceneGeometry& g, const Vec3f& d) {
  return {4 * g.cellMargin() / length(d)};
}

// "N bytes" for describe(), which the benchmark parses.
std::string bytesText(size_t bytes);

}  // namespace lancer::accel
