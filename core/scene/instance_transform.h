// InstanceTransform: a placement of geometry built in a space of its own (a prototype's, a
// plant's repeated branch) into the scene, in double, with what a hit needs carried across:
// the point and its error bound, the unit normals and their derivatives, the tangents.
// Shared by the core's instances (core/scene/instances.cpp) and the shapes that place
// their own pieces (the lsystem plugin).
#pragma once
#include <array>
#include <cmath>

#include "core/geometry/shape.h"
#include "core/geometry/surface_derivatives.h"
#include "core/math/float_error.h"
#include "core/math/transform.h"

namespace lancer {

// An instance's placement: to world and back, in double.
struct InstanceTransform {
  explicit InstanceTransform(const Transform& t) : toWorld(t), toObject(t.inverse()) {}
  Transform toWorld, toObject;

  // M^T v for the linear part M of toWorld: world normals to (unnormalised) prototype normals.
  Vec3d transposeTimes(const Vec3d& v) const {
    const std::array<double, 16>& m = toWorld.matrix();
    return {m[0] * v.x + m[4] * v.y + m[8] * v.z, m[1] * v.x + m[5] * v.y + m[9] * v.z,
            m[2] * v.x + m[6] * v.y + m[10] * v.z};
  }

  // The point p (error box e) of the prototype's space in world space. The bound adds to
  // |M| e the rounding of the product to float and the difference between this double
  // transform and the float one Embree traces with: gamma(4) (|M| |p| + |translation|).
  // (p and e by value: the outputs may be the inputs.)
  void point(const Vec3f p, const Vec3f e, Vec3f& pWorld, Vec3f& eWorld) const {
    const std::array<double, 16>& m = toWorld.matrix();
    pWorld = Vec3f(toWorld.point(Vec3d(p)));
    for (int r = 0; r < 3; ++r) {
      double propagated = 0, magnitude = std::abs(m[4 * r + 3]);
      for (int c = 0; c < 3; ++c) {
        propagated += std::abs(m[4 * r + c]) * double(e[c]);
        magnitude += std::abs(m[4 * r + c]) * std::abs(double(p[c]));
      }
      eWorld[r] = float(propagated + double(gamma(4)) * magnitude);
    }
  }

  // The unit normal and its derivatives in world space: n = N m / |N m| with N the
  // inverse transpose, so dn = unitVectorDerivative(N m, N dm).
  Vec3f unitNormal(const Vec3f& n) const {
    Vec3d w = toWorld.normal(Vec3d(n));
    double len = length(w);
    return len > 0 ? Vec3f(w / len) : n;
  }
  Vec3f normalDerivative(const Vec3f& n, const Vec3f& dn) const {
    if (isBlack(dn)) return dn;
    return Vec3f(unitVectorDerivative(toWorld.normal(Vec3d(n)), toWorld.normal(Vec3d(dn))));
  }

  // A world ray in the object's space (t is the same along both).
  Ray rayToObject(const Ray& ray) const {
    Ray local = ray;
    local.origin = toObject.point(ray.origin);
    local.direction = toObject.vector(ray.direction);
    return local;
  }

  // What areas are multiplied by: exact under rotations, uniform scales and translations;
  // under other transforms |det|^(2/3), on average only.
  double areaScale() const {
    double scale = 1;
    if (!toWorld.isSimilarity(&scale)) scale = std::cbrt(std::abs(toWorld.determinant()));
    return scale * scale;
  }

  // A point sampled on the object's surface, in world space.
  void sampleToWorld(SurfaceSample& s) const {
    point(s.p, s.pError, s.p, s.pError);
    s.n = unitNormal(s.n);
  }

  void hitToWorld(SurfaceHit& s) const {
    point(s.p, s.pError, s.p, s.pError);
    s.dndu = normalDerivative(s.ns, s.dndu);
    s.dndv = normalDerivative(s.ns, s.dndv);
    s.ng = unitNormal(s.ng);
    s.ns = unitNormal(s.ns);
    s.dpdu = toWorld.vector(s.dpdu);
    s.dpdv = toWorld.vector(s.dpdv);
  }

  // Shape::addDerivatives for a shape placed by this transform: the shape reads its own
  // hit (p, ng, ns) in its space, and its derivatives come back to world space. Shapes that
  // fill them in surfaceHit leave them alone: s has them already.
  void addDerivatives(const Shape& shape, const RayHit& hit, SurfaceHit& s) const {
    SurfaceHit local = s;
    local.p = toObject.point(s.p);
    local.ng = Vec3f(normalize(transposeTimes(Vec3d(s.ng))));
    local.ns = Vec3f(normalize(transposeTimes(Vec3d(s.ns))));
    local.dpdu = local.dpdv = local.dndu = local.dndv = Vec3f(0.f);
    shape.addDerivatives(hit, local);
    if (isBlack(local.dpdu) && isBlack(local.dpdv) && isBlack(local.dndu) && isBlack(local.dndv)) return;
    s.dpdu = toWorld.vector(local.dpdu);
    s.dpdv = toWorld.vector(local.dpdv);
    s.dndu = normalDerivative(local.ns, local.dndu);
    s.dndv = normalDerivative(local.ns, local.dndv);
  }
};

}  // namespace lancer
