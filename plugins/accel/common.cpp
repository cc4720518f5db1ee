#include "plugins/accel/common.h"

#include <cstdio>

#include "core/error.h"
#include "core/geometry/triangle_mesh.h"
#include "core/params/params.h"
#include "core/scene/scene.h"

namespace lancer::accel {

uint32_t objectMask(bool visibleToCamera, bool castsShadows) {
  // As scene_loader.cpp's attach(): every object is seen by secondary rays.
  return kSecondaryRayMask | (visibleToCamera ? kCameraRayMask : 0u) | (castsShadows ? kShadowRayMask : 0u);
}

namespace {

void refuseUntraceable(const Scene& scene, const char* accelerator) {
  for (const SceneObject& o : scene.objects) {
    if (o.shape->triangleMesh() || o.shape->userGeometry()) continue;
    std::string type = o.type.empty() ? std::string() : "'" + o.type + "' (" + o.shape->describe() + ")";
    throw Error(scene.name + ": " + (o.path.empty() ? o.name : o.path) + ": the '" + accelerator +
                "' accelerator cannot trace " + (type.empty() ? o.shape->describe() : type) +
                "; use \"accelerator\": {\"type\": \"embree\"}");
  }
}

}  // namespace

SceneGeometry SceneGeometry::gather(const Scene& scene, const char* accelerator) {
  refuseUntraceable(scene, accelerator);
  SceneGeometry g;
  g.userByGeom.assign(scene.objects.size(), nullptr);
  size_t total = 0;
  for (const SceneObject& o : scene.objects) {
    if (const TriangleMesh* m = o.shape->triangleMesh())
      total += m->triangleCount();
    else
      total += o.shape->userPrimitiveCount();
  }
  g.prims.reserve(total);
  g.bounds.reserve(total);
  for (size_t id = 0; id < scene.objects.size(); ++id) {
    const SceneObject& o = scene.objects[id];
    uint32_t mask = objectMask(o.visibleToCamera, o.castsShadows);
    if (mask > 0xffff) throw Error("accel: object mask does not fit 16 bits");
    if (const TriangleMesh* m = o.shape->triangleMesh()) {
      for (uint32_t t = 0; t < m->triangleCount(); ++t) {
        const uint32_t* tri = m->triangle(t);
        Primitive p{m->position(tri[0]),
                    m->position(tri[1]),
                    m->position(tri[2]),
                    uint32_t(id),
                    t,
                    uint16_t(mask),
                    0};
        // Embree skips triangles with non-finite vertices; so do we.
        if (!isFinite(p.p0) || !isFinite(p.p1) || !isFinite(p.p2)) continue;
        Box b;
        b.extend(p.p0);
        b.extend(p.p1);
        b.extend(p.p2);
        g.prims.push_back(p);
        g.bounds.push_back(b);
        ++g.triangles;
      }
    } else if (const UserGeometry* u = o.shape->userGeometry()) {
      g.userByGeom[id] = u;
      for (uint32_t k = 0; k < o.shape->userPrimitiveCount(); ++k) {
        Box b;
        u->bounds(k, b.lo, b.hi);
        if (!isFinite(b.lo) || !isFinite(b.hi) || b.empty()) continue;
        Primitive p{Vec3f(0.f), Vec3f(0.f), Vec3f(0.f), uint32_t(id), k, uint16_t(mask), 1};
        g.prims.push_back(p);
        g.bounds.push_back(b);
        ++g.userPrimitives;
      }
    }
  }
  for (const Box& b : g.bounds) g.sceneBounds.extend(b);
  if (!g.sceneBounds.empty()) {
    g.maxAbsCoordinate = std::max(maxComponent(abs(g.sceneBounds.lo)), maxComponent(abs(g.sceneBounds.hi)));
    g.diagonal = length(g.sceneBounds.hi - g.sceneBounds.lo);
  }
  return g;
}

float SceneGeometry::cellMargin() const {
  // A few 1e-6 of the scene's size (rounding of plane parameters along a walk within
  // the scene) plus 4 ulps of its largest coordinate (rounding of the points where a
  // walk starts or steps), and never zero.
  float ulp = nextFloatUp(maxAbsCoordinate) - maxAbsCoordinate;
  return std::max(4e-6f * diagonal + 4 * ulp, std::numeric_limits<float>::min() * 16);
}

RayData::RayData(const Ray& r) : o(r.origin), d(r.direction), tMin(r.tMin), mask(r.mask) {
  for (int a = 0; a < 3; ++a) {
    inv[a] = 1.0f / d[a];  // +-inf for +-0
    sign[a] = std::signbit(d[a]) ? 1 : 0;
  }
  Vec3f ad = abs(d);
  kz = ad.x >= ad.y ? (ad.x >= ad.z ? 0 : 2) : (ad.y >= ad.z ? 1 : 2);
  kx = (kz + 1) % 3;
  ky = (kx + 1) % 3;
  if (d[kz] < 0) std::swap(kx, ky);  // keeps the winding, so U, V, W keep their sign
  Sx = d[kx] / d[kz];
  Sy = d[ky] / d[kz];
  Sz = 1.0f / d[kz];
}

// ---- triangle/box overlap (Akenine-Moeller 2001), in double --------------------------

namespace {

inline bool axisSeparates(const Vec3d& axis, const Vec3d& v0, const Vec3d& v1, const Vec3d& v2,
                          const Vec3d& h) {
  double p0 = dot(axis, v0), p1 = dot(axis, v1), p2 = dot(axis, v2);
  double r = h.x * std::abs(axis.x) + h.y * std::abs(axis.y) + h.z * std::abs(axis.z);
  double lo = std::min(p0, std::min(p1, p2)), hi = std::max(p0, std::max(p1, p2));
  // A relative slack of a few ulps of double keeps the test conservative.
  double slack = 1e-12 * (std::abs(lo) + std::abs(hi) + r);
  return lo > r + slack || hi < -r - slack;
}

}  // namespace

bool primitiveOverlapsBox(const SceneGeometry& g, uint32_t i, const Vec3f& lo, const Vec3f& hi) {
  const Box& b = g.bounds[i];
  if (b.lo.x > hi.x || b.lo.y > hi.y || b.lo.z > hi.z || b.hi.x < lo.x || b.hi.y < lo.y || b.hi.z < lo.z)
    return false;
  const Primitive& p = g.prims[i];
  if (p.user) return true;
  Vec3d c = (Vec3d(lo) + Vec3d(hi)) * 0.5, h = (Vec3d(hi) - Vec3d(lo)) * 0.5;
  Vec3d v0 = Vec3d(p.p0) - c, v1 = Vec3d(p.p1) - c, v2 = Vec3d(p.p2) - c;
  Vec3d e[3] = {v1 - v0, v2 - v1, v0 - v2};
  // The nine edge x axis directions.
  for (int k = 0; k < 3; ++k) {
    Vec3d axes[3] = {Vec3d(0, -e[k].z, e[k].y), Vec3d(e[k].z, 0, -e[k].x), Vec3d(-e[k].y, e[k].x, 0)};
    for (const Vec3d& a : axes)
      if (!(a.x == 0 && a.y == 0 && a.z == 0) && axisSeparates(a, v0, v1, v2, h)) return false;
  }
  // The triangle's plane (the box's own axes were the bounds test above).
  Vec3d n = cross(e[0], e[1]);
  if (!(n.x == 0 && n.y == 0 && n.z == 0) && axisSeparates(n, v0, v1, v2, h)) return false;
  return true;
}

// ---- mailbox ---------------------------------------------------------------------------

Mailbox& Mailbox::begin(uint64_t owner, size_t count) {
  thread_local Mailbox box;
  if (box.owner_ != owner || box.stamps_.size() < count) {
    box.owner_ = owner;
    box.stamps_.assign(count, 0);
    box.ray_ = 0;
  }
  if (++box.ray_ == 0) {  // wrapped around: forget every stamp
    std::fill(box.stamps_.begin(), box.stamps_.end(), 0);
    box.ray_ = 1;
  }
  return box;
}

bool readBoundsParameter(const Params& p, Box& bounds) {
  if (!p.has("bounds")) return false;
  std::vector<double> b = p.numbers("bounds");
  if (b.size() != 6 || !(b[0] < b[3] && b[1] < b[4] && b[2] < b[5]))
    p.fail("bounds", "expected [x0, y0, z0, x1, y1, z1] with x0 < x1, y0 < y1, z0 < z1");
  bounds.lo = Vec3f(float(b[0]), float(b[1]), float(b[2]));
  bounds.hi = Vec3f(float(b[3]), float(b[4]), float(b[5]));
  return true;
}

uint64_t newAcceleratorId() {
  static std::atomic<uint64_t> next{1};
  return next++;
}

std::string bytesText(size_t bytes) {
  return std::to_string(bytes) + " bytes";
}

}  // namespace lancer::accel
