// "sphere": center, radius, placed by an optional similarity transform.
//
// Intersected as Embree user geometry in double precision, relative to the centre:
// with o' = o - c, |o' + t d|^2 = r^2 is a d.d t^2 + 2 (o'.d) t + (o'.o' - r^2) = 0,
// solved by the stable quadratic. Far from the origin (c at 1e5) float would lose
// most digits of o'; double keeps them. The hit is then reprojected onto the sphere
// (p = c + r (p - c) / |p - c|, in double), so the only error left is the rounding to
// float: half an ulp per component.
#include <cmath>

#include "core/error.h"
#include "core/geometry/solid.h"
#include "core/math/float_error.h"
#include "core/math/quadratic.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"

namespace lancer {

namespace {

class Sphere final : public Shape, public UserGeometry, public Solid {
 public:
  Sphere(const Vec3d& center, double radius, const Transform& toWorld)
      : toWorld_(toWorld), toObject_(toWorld.inverse()) {
    double scale = 1;
    toWorld.isSimilarity(&scale);
    center_ = toWorld.point(center);
    radius_ = radius * scale;
    objectCenter_ = center;
  }

  uint32_t attach(EmbreeScene& scene, uint32_t mask) override { return scene.addUserGeometry(this, 1, mask); }

  void bounds(uint32_t, Vec3f& lo, Vec3f& hi) const override {
    Vec3d r(radius_);
    lo = Vec3f(center_ - r);
    hi = Vec3f(center_ + r);
    // Widen by an ulp so that rounding to float never cuts the sphere.
    for (int i = 0; i < 3; ++i) {
      lo[i] = nextFloatDown(lo[i]);
      hi[i] = nextFloatUp(hi[i]);
    }
  }

  bool intersect(uint32_t, const Ray& ray, RayHit& hit) const override {
    double t;
    if (!closestRoot(ray, hit.t, t)) return false;
    hit.t = float(t);
    Vec3d p = Vec3d(ray.origin) + Vec3d(ray.direction) * t;
    hit.ng = Vec3f(p - center_);
    hit.u = hit.v = 0;
    return true;
  }

  SurfaceHit surfaceHit(const Ray& ray, const RayHit& hit) const override {
    return hitAt(Vec3d(ray.origin) + Vec3d(ray.direction) * double(hit.t), Vec3d(ray.direction));
  }

  const Solid* solid() const override { return this; }
  const UserGeometry* userGeometry() const override { return this; }
  uint32_t userPrimitiveCount() const override { return 1; }

  void crossings(const Vec3d& origin, const Vec3d& direction, double tMin, double tMax,
                 std::vector<Crossing>& out) const override {
    Vec3d o = origin - center_;
    double t[2];
    if (!solveQuadratic(dot(direction, direction), 2 * dot(o, direction), dot(o, o) - radius_ * radius_, t[0],
                        t[1]))
      return;
    for (int k = 0; k < 2; ++k) {
      if (t[k] <= tMin || t[k] >= tMax) continue;
      Crossing c;
      c.t = t[k];
      c.entering = k == 0;
      c.normal = normalize(o + direction * t[k]);
      c.uv = sphericalUv(toObject_.point(center_ + c.normal * radius_) - objectCenter_);
      out.push_back(c);
    }
  }

  void solidBounds(Vec3d& lower, Vec3d& upper) const override {
    lower = center_ - Vec3d(radius_);
    upper = center_ + Vec3d(radius_);
  }

  SurfaceHit crossingHit(const Vec3d& origin, const Vec3d& direction, const Crossing& c) const override {
    return hitAt(origin + direction * c.t, direction);
  }

  // p: the hit as computed along the ray of this direction.
  SurfaceHit hitAt(const Vec3d& p, const Vec3d& direction) const {
    // p - c gives the normal's direction while p is within rounding of the surface. On a
    // sphere smaller than the rounding of p itself (radius 1e-30: Embree's float t alone is
    // off by more), p can land on the centre, and p - c = 0 gave a NaN normal (issue 11's
    // torture suite). The ray then passes within rounding of the centre, where the sphere
    // faces it: the normal is -direction.
    Vec3d toP = p - center_;
    Vec3d n = lengthSquared(toP) > 0 ? normalize(toP) : -normalize(direction);
    Vec3d onSphere = center_ + n * radius_;
    SurfaceHit s;
    s.p = Vec3f(onSphere);
    s.pError = abs(s.p) * gamma(2);
    s.ng = Vec3f(n);
    s.ns = s.ng;
    Vec3d local = toObject_.point(onSphere) - objectCenter_;
    s.objectP = Vec3f(toObject_.point(onSphere));
    s.uv = sphericalUv(local);
    tangents(local, s);
    s.primId = 0;
    return s;
  }

  // dp/du and dp/dv of sphericalUv's parameterisation, in object space then through the
  // transform (a similarity). With theta = pi v from -y and phi = 2 pi u,
  //   p = c + r (sin theta cos phi, -cos theta, -sin theta sin phi),
  //   dp/du = 2 pi r sin theta (-sin phi, 0, -cos phi),
  //   dp/dv = pi r (cos theta cos phi, sin theta, -cos theta sin phi).
  // The unit normal is (p - c) / r, so dn/du = dp/du / r and dn/dv = dp/dv / r (world
  // radius and world tangents: the similarity scales both alike). Within 1e-6 rad of a
  // pole dp/du vanishes (and u is undefined): it is replaced by the tangent it tends to,
  // of dp/dv's length, so that the frame stays non-degenerate.
  void tangents(const Vec3d& local, SurfaceHit& s) const {
    double r = length(local);
    if (!(r > 0)) return;
    double rho = std::hypot(local.x, local.z);
    double sinTheta = rho / r, cosTheta = -local.y / r;
    // phi = atan2(-z, x): its cosine and sine straight from the point.
    double cosPhi = rho > 0 ? local.x / rho : 1.0, sinPhi = rho > 0 ? -local.z / rho : 0.0;
    Vec3d dpdv = Vec3d(cosTheta * cosPhi, sinTheta, -cosTheta * sinPhi) * (M_PI * r);
    Vec3d dpdu = Vec3d(-sinPhi, 0, -cosPhi) * (2 * M_PI * r * sinTheta);
    if (sinTheta < 1e-6) dpdu = Vec3d(-sinPhi, 0, -cosPhi) * (M_PI * r);
    Vec3d wu = toWorld_.vector(dpdu), wv = toWorld_.vector(dpdv);
    s.dpdu = Vec3f(wu);
    s.dpdv = Vec3f(wv);
    s.dndu = Vec3f(wu / radius_);
    s.dndv = Vec3f(wv / radius_);
  }

  float area() const override { return float(4 * M_PI * radius_ * radius_); }

  SurfaceSample sampleArea(Vec2f u, float) const override {
    double z = 1 - 2 * double(u.x), r = std::sqrt(std::max(0.0, 1 - z * z)), phi = 2 * M_PI * u.y;
    Vec3d n{r * std::cos(phi), r * std::sin(phi), z};
    SurfaceSample s;
    s.p = Vec3f(center_ + n * radius_);
    s.pError = abs(s.p) * gamma(2);
    s.n = Vec3f(n);
    return s;
  }

  std::string describe() const override { return "sphere"; }

  // u: azimuth about +y from +x in [0,1) (right-handed, so +x turns towards -z); v: -y (0) to +y (1).
  static Vec2f sphericalUv(const Vec3d& d) {
    double phi = std::atan2(-d.z, d.x);
    if (phi < 0) phi += 2 * M_PI;
    double len = length(d);
    double v = len > 0 ? std::acos(std::clamp(-d.y / len, -1.0, 1.0)) / M_PI : 0.5;
    float u = float(phi / (2 * M_PI));
    if (u >= 1.0f) u = 0.0f;
    return {u, float(v)};
  }

 private:
  // The nearest root in (ray.tMin, tMax), in double.
  bool closestRoot(const Ray& ray, float tMax, double& t) const {
    Vec3d o = Vec3d(ray.origin) - center_, d(ray.direction);
    double a = dot(d, d), b = 2 * dot(o, d), c = dot(o, o) - radius_ * radius_;
    double t0, t1;
    if (!solveQuadratic(a, b, c, t0, t1)) return false;
    double lo = ray.tMin, hi = tMax;
    if (t0 > lo && t0 < hi)
      t = t0;
    else if (t1 > lo && t1 < hi)
      t = t1;
    else
      return false;
    // Embree keeps t as a float: a root that rounds to tMin or below is not in range.
    return float(t) > ray.tMin && float(t) < tMax;
  }

  Transform toWorld_, toObject_;
  Vec3d center_, objectCenter_;
  double radius_ = 1;
};

std::unique_ptr<Shape> makeSphere(const Params& params, BuildContext&) {
  Vec3d center = params.vec3d("center", Vec3d(0.0));
  double radius = params.positive("radius", 1.0);
  Transform toWorld = readTransform(params, "transform");
  if (!toWorld.isSimilarity())
    params.fail("transform",
                "a sphere takes only rotations, uniform scales and translations (use a quadric ellipsoid)");
  return std::make_unique<Sphere>(center, radius, toWorld);
}

}  // namespace

LANCER_REGISTER_TYPE(Shape, "sphere", makeSphere);

}  // namespace lancer
