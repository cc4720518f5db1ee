// Helpers for the surface derivatives of SurfaceHit (dpdu, dpdv, dndu, dndv), shared by the
// core shapes and the geometry plugins. Everything is in double.
//
// Implicit surfaces (quadrics, algebraic, torus, implicit) define (u, v) as functions of the
// point, u(p) and v(p), with 3D gradients gu = grad u and gv = grad v. The tangents dp/du and
// dp/dv are the tangent vectors with du = 1, dv = 0 and du = 0, dv = 1: with g the normal,
// dp/du is orthogonal to g and gv, dp/dv to g and gu, so
//     dp/du = (gv x g) / D,  dp/dv = (g x gu) / D,  D = gu . (gv x g) = det[gu, gv, g].
// D = 0 where the (u, v) map is singular on the surface (a pole, an axis, a point where
// the surface is vertical to a projected coordinate): there a frame is used instead.
#pragma once
#include <cmath>

#include "core/math/vec.h"

namespace lancer {

// The tangents of (u, v) from the gradients of u and v and the normal direction g (any
// length). False where the parameterisation is singular (|D| at most 1e-9 of
// |gu| |gv| |g|, i.e. the gradients nearly dependent in the tangent plane) or not finite.
inline bool tangentsFromUvGradients(const Vec3d& g, const Vec3d& gu, const Vec3d& gv, Vec3d& dpdu,
                                    Vec3d& dpdv) {
  Vec3d a = cross(gv, g), b = cross(g, gu);
  double det = dot(gu, a);
  double scale = length(gu) * length(gv) * length(g);
  if (!std::isfinite(det) || !std::isfinite(scale) || !(std::abs(det) > 1e-9 * scale)) return false;
  dpdu = a / det;
  dpdv = b / det;
  return isFinite(dpdu) && isFinite(dpdv);
}

// Two orthogonal tangents of the unit normal n, both of length `scale`: the fallback frame
// where a shape's (u, v) is singular or missing.
inline void tangentFrame(const Vec3d& n, double scale, Vec3d& dpdu, Vec3d& dpdv) {
  Vec3d a = std::abs(n.x) > 0.9 ? Vec3d(0, 1, 0) : Vec3d(1, 0, 0);
  Vec3d s = normalize(cross(a, n));
  dpdu = s * scale;
  dpdv = cross(n, s) * scale;
}

// The derivative of the unit vector m / |m| when m changes by dm (m not zero):
// (dm - n (n . dm)) / |m|, n = m / |m|.
inline Vec3d unitVectorDerivative(const Vec3d& m, const Vec3d& dm) {
  double len = length(m);
  if (!(len > 0) || !std::isfinite(len)) return Vec3d(0.0);
  Vec3d n = m / len;
  return (dm - n * dot(n, dm)) / len;
}

// The gradient of the azimuth atan2(y, x) / 2 pi (in turns) about the z axis, at (x, y)
// relative to that axis: (-y, x, 0) / (2 pi (x^2 + y^2)); zero on the axis (undefined).
inline Vec3d azimuthGradient(double x, double y) {
  double r2 = x * x + y * y;
  if (!(r2 > 0)) return Vec3d(0.0);
  return Vec3d(-y, x, 0) / (2 * M_PI * r2);
}

}  // namespace lancer
