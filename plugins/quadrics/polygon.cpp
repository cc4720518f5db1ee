// "polygon": a planar simple n-gon, convex or not, intersected as the seed's 3.4.2.4: the
// ray meets the polygon's plane (3.4.2.3, t = -(n.o + D) / (n.d)), then an inclusion test
// decides whether that point is inside (3.1.2.3, polygon_inclusion.h).
//
//   {"type": "polygon", "vertices": [[0,0,0], [2,0,0], [2,1,0], [1,1,0], [1,2,0], [0,2,0]],
//    "inclusion": "crossing"}
//
// Parameters
//   vertices             >= 3 points, as a list of [x, y, z] triples or a flat list of numbers.
//                        The polygon closes itself (do not repeat the first vertex). It must be
//                        simple (no two edges cross or touch, no zero-length edge, non-zero
//                        area) and planar: every vertex within planarity_tolerance of the
//                        best plane, or the scene is refused naming the worst vertex.
//   inclusion            "crossing" (default): crossing number with the half-open rule;
//                        "angle_sum": the sum of the angles subtended by the edges.
//                        They agree everywhere except on the boundary itself.
//   planarity_tolerance  (default 1e-5) the largest distance of a vertex from the plane,
//                        relative to the diagonal of the vertices' bounding box.
//   transform            any affine transform.
//
// Geometry: the plane's normal is the Newell normal of the vertex order (the right-hand
// rule: counter-clockwise seen from the side it points to), carried by the inverse
// transpose; the vertices are projected onto the plane. The inclusion test runs in 2D on
// the two world axes other than the normal's dominant one (the projection copies
// coordinates, no arithmetic). (u, v): object-space plane coordinates, u along the first
// edge (v0 -> v1) and v along n x u, normalised to the polygon's bounding rectangle in
// those axes. Shading is two-sided as for every lancer surface. Area lights: the polygon is
// triangulated by ear clipping for uniform area sampling.
#include <algorithm>

#include "core/error.h"
#include "core/geometry/shape.h"
#include "core/math/float_error.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "plugins/quadrics/polygon_inclusion.h"

namespace lancer {
namespace {

using polygon::Point2;

double cross2(const Point2& o, const Point2& a, const Point2& b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Do the closed segments ab and cd share a point?
bool segmentsMeet(const Point2& a, const Point2& b, const Point2& c, const Point2& d) {
  double d1 = cross2(c, d, a), d2 = cross2(c, d, b), d3 = cross2(a, b, c), d4 = cross2(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto onSegment = [](const Point2& p, const Point2& q, const Point2& r) {  // r on pq, given collinear
    return std::min(p.x, q.x) <= r.x && r.x <= std::max(p.x, q.x) && std::min(p.y, q.y) <= r.y &&
           r.y <= std::max(p.y, q.y);
  };
  return (d1 == 0 && onSegment(c, d, a)) || (d2 == 0 && onSegment(c, d, b)) ||
         (d3 == 0 && onSegment(a, b, c)) || (d4 == 0 && onSegment(a, b, d));
}

// Ear clipping of a simple polygon (indices into pts), for area sampling only.
std::vector<uint32_t> triangulate(const std::vector<Point2>& pts) {
  size_t n = pts.size();
  double area2 = 0;
  for (size_t i = 0, j = n - 1; i < n; j = i++) area2 += pts[j].x * pts[i].y - pts[i].x * pts[j].y;
  double orient = area2 > 0 ? 1 : -1;
  std::vector<uint32_t> ring(n), tris;
  for (size_t i = 0; i < n; ++i) ring[i] = uint32_t(i);
  while (ring.size() > 3) {
    size_t m = ring.size();
    bool clipped = false;
    for (size_t i = 0; i < m && !clipped; ++i) {
      uint32_t a = ring[(i + m - 1) % m], b = ring[i], c = ring[(i + 1) % m];
      double turn = orient * cross2(pts[a], pts[b], pts[c]);
      if (turn < 0) continue;  // a reflex vertex is no ear
      bool empty = true;
      for (uint32_t k : ring) {
        if (k == a || k == b || k == c || turn == 0) continue;
        if (orient * cross2(pts[a], pts[b], pts[k]) >= 0 && orient * cross2(pts[b], pts[c], pts[k]) >= 0 &&
            orient * cross2(pts[c], pts[a], pts[k]) >= 0) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      if (turn > 0) tris.insert(tris.end(), {a, b, c});  // a collinear vertex is dropped
      ring.erase(ring.begin() + long(i));
      clipped = true;
    }
    if (!clipped) break;  // rounding left no ear: fan the rest (never seen for simple input)
  }
  for (size_t i = 1; i + 1 < ring.size(); ++i) tris.insert(tris.end(), {ring[0], ring[i], ring[i + 1]});
  return tris;
}

class Polygon final : public Shape, public UserGeometry {
 public:
  Polygon(const std::vector<Vec3d>& objectVerts, const Vec3d& objectNormal, bool angleSum,
          const Transform& toWorld)
      : angleSum_(angleSum), toWorld_(toWorld), toObject_(toWorld.inverse()) {
    size_t n = objectVerts.size();
    normal_ = normalize(toWorld.normal(objectNormal));
    Vec3d centroid(0.0);
    for (const Vec3d& v : objectVerts) centroid += toWorld.point(v) / double(n);
    d_ = -dot(normal_, centroid);
    axis_ = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(normal_[i]) > std::abs(normal_[axis_])) axis_ = i;
    int i1 = (axis_ + 1) % 3, i2 = (axis_ + 2) % 3;
    rectLo_ = {INFINITY, INFINITY};
    rectHi_ = {-INFINITY, -INFINITY};
    for (const Vec3d& v : objectVerts) {
      Vec3d w = toWorld.point(v);
      w -= normal_ * (dot(normal_, w) + d_);  // onto the plane
      world_.push_back(w);
      proj_.push_back({w[i1], w[i2]});
      rectLo_ = {std::min(rectLo_.x, w[i1]), std::min(rectLo_.y, w[i2])};
      rectHi_ = {std::max(rectHi_.x, w[i1]), std::max(rectHi_.y, w[i2])};
      worldLo_ = min(worldLo_, w);
      worldHi_ = max(worldHi_, w);
    }
    // (u, v) frame in object space: u along the first edge, v = n x u.
    Vec3d nObj = normalize(objectNormal), e = objectVerts[1] - objectVerts[0];
    uAxis_ = normalize(e - nObj * dot(nObj, e));
    vAxis_ = cross(nObj, uAxis_);
    origin_ = objectVerts[0];
    std::vector<Point2> plane;
    uvLo_ = {INFINITY, INFINITY};
    uvHi_ = {-INFINITY, -INFINITY};
    for (const Vec3d& v : objectVerts) {
      Point2 q{dot(v - origin_, uAxis_), dot(v - origin_, vAxis_)};
      plane.push_back(q);
      uvLo_ = {std::min(uvLo_.x, q.x), std::min(uvLo_.y, q.y)};
      uvHi_ = {std::max(uvHi_.x, q.x), std::max(uvHi_.y, q.y)};
    }
    tris_ = triangulate(plane);
    double sum = 0;
    for (size_t t = 0; t < tris_.size(); t += 3) {
      sum += 0.5 *
             length(cross(world_[tris_[t + 1]] - world_[tris_[t]], world_[tris_[t + 2]] - world_[tris_[t]]));
      areaCdf_.push_back(sum);
    }
    area_ = sum;
  }

  uint32_t attach(EmbreeScene& scene, uint32_t mask) override { return scene.addUserGeometry(this, 1, mask); }

  void bounds(uint32_t, Vec3f& lo, Vec3f& hi) const override {
    for (int i = 0; i < 3; ++i) {
      lo[i] = nextFloatDown(float(worldLo_[i]));
      hi[i] = nextFloatUp(float(worldHi_[i]));
    }
  }

  // The ray's parameter at the plane, in double; false when parallel (a ray within the plane
  // sees the polygon edge-on: a miss).
  bool planeHit(const Ray& ray, double& t) const {
    Vec3d o(ray.origin), d(ray.direction);
    double nd = dot(normal_, d);
    if (nd == 0) return false;
    t = -(dot(normal_, o) + d_) / nd;
    return std::isfinite(t);
  }

  bool inside(const Vec3d& p) const {
    Point2 q{p[(axis_ + 1) % 3], p[(axis_ + 2) % 3]};
    if (q.x < rectLo_.x || q.x > rectHi_.x || q.y < rectLo_.y || q.y > rectHi_.y) return false;
    return angleSum_ ? polygon::insideAngleSum(proj_.data(), proj_.size(), q)
                     : polygon::insideCrossing(proj_.data(), proj_.size(), q);
  }

  bool intersect(uint32_t, const Ray& ray, RayHit& hit) const override {
    double t;
    if (!planeHit(ray, t) || !(t > ray.tMin)) return false;
    float tf = float(t);
    if (!(tf > ray.tMin) || !(tf < hit.t)) return false;
    if (!inside(Vec3d(ray.origin) + Vec3d(ray.direction) * t)) return false;
    hit.t = tf;
    hit.u = hit.v = 0;
    hit.ng = Vec3f(normal_);
    return true;
  }

  // The hit recomputed in double and projected onto the plane, so only the rounding to
  // float remains (gamma(2) |p|, one ulp of margin) plus the projection's own double
  // rounding (a few eps_double of |p| + |D|).
  SurfaceHit surfaceHit(const Ray& ray, const RayHit& hit) const override {
    double t = hit.t;
    planeHit(ray, t);
    return hitAt(Vec3d(ray.origin) + Vec3d(ray.direction) * t);
  }

  SurfaceHit hitAt(Vec3d p) const {
    p -= normal_ * (dot(normal_, p) + d_);
    SurfaceHit s;
    s.p = Vec3f(p);
    constexpr double epsD = std::numeric_limits<double>::epsilon();
    for (int i = 0; i < 3; ++i)
      s.pError[i] = float(gamma(2) * std::abs(p[i]) + 8 * epsD * (std::abs(p[i]) + std::abs(d_)));
    s.ng = Vec3f(normal_);
    s.ns = s.ng;
    Vec3d local = toObject_.point(p);
    s.objectP = Vec3f(local);
    Vec3d rel = local - origin_;
    auto unit = [](double x, double lo, double hi) {
      return float(std::clamp((x - lo) / (hi - lo), 0.0, 1.0));
    };
    s.uv = {unit(dot(rel, uAxis_), uvLo_.x, uvHi_.x), unit(dot(rel, vAxis_), uvLo_.y, uvHi_.y)};
    // u and v are the object-space plane coordinates along uAxis_ and vAxis_ over the
    // bounding rectangle's sides: dp/du and dp/dv are those axes times the sides, carried to
    // world space (tangent to the world plane: normal_ is the inverse transpose of the
    // object normal). A plane: dndu = dndv = 0.
    s.dpdu = Vec3f(toWorld_.vector(uAxis_ * (uvHi_.x - uvLo_.x)));
    s.dpdv = Vec3f(toWorld_.vector(vAxis_ * (uvHi_.y - uvLo_.y)));
    return s;
  }

  float area() const override { return float(area_); }

  SurfaceSample sampleArea(Vec2f u, float uPick) const override {
    size_t t = std::min<size_t>(
        std::upper_bound(areaCdf_.begin(), areaCdf_.end(), double(uPick) * area_) - areaCdf_.begin(),
        areaCdf_.size() - 1);
    double su = std::sqrt(double(u.x)), b1 = 1 - su, b2 = double(u.y) * su, b0 = 1 - b1 - b2;
    Vec3d p = world_[tris_[3 * t]] * b0 + world_[tris_[3 * t + 1]] * b1 + world_[tris_[3 * t + 2]] * b2;
    SurfaceHit h = hitAt(p);
    return {h.p, h.pError, h.ng};
  }

  std::string describe() const override {
    return "polygon (" + std::to_string(world_.size()) + " vertices, " +
           (angleSum_ ? "angle_sum" : "crossing") + ")";
  }

 private:
  bool angleSum_;
  Transform toWorld_, toObject_;
  Vec3d normal_;
  double d_ = 0;
  int axis_ = 2;
  std::vector<Vec3d> world_;
  std::vector<Point2> proj_;
  Point2 rectLo_, rectHi_, uvLo_, uvHi_;
  Vec3d worldLo_{INFINITY}, worldHi_{-INFINITY};
  Vec3d uAxis_, vAxis_, origin_;
  std::vector<uint32_t> tris_;
  std::vector<double> areaCdf_;
  double area_ = 0;
};

std::vector<Vec3d> readVertices(const Params& params) {
  const Json& raw = params.raw("vertices");
  std::vector<Vec3d> out;
  auto number = [&](const Json& v) {
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      params.fail("vertices", "expected finite numbers, got " + describeJson(v));
    return v.get<double>();
  };
  if (!raw.is_array() || raw.empty())
    params.fail("vertices",
                "expected a list of [x, y, z] triples or a flat list of numbers, got " + describeJson(raw));
  if (raw[0].is_array()) {
    for (const Json& v : raw) {
      if (!v.is_array() || v.size() != 3)
        params.fail("vertices", "expected [x, y, z] triples, got " + describeJson(v));
      out.push_back({number(v[0]), number(v[1]), number(v[2])});
    }
  } else {
    if (raw.size() % 3 != 0) params.fail("vertices", "expected a flat list of x, y, z triples");
    for (size_t i = 0; i < raw.size(); i += 3)
      out.push_back({number(raw[i]), number(raw[i + 1]), number(raw[i + 2])});
  }
  if (out.size() < 3)
    params.fail("vertices", "a polygon needs at least 3 vertices, got " + std::to_string(out.size()));
  return out;
}

std::unique_ptr<Shape> makePolygon(const Params& params, BuildContext&) {
  std::vector<Vec3d> v = readVertices(params);
  size_t n = v.size();
  for (size_t i = 0; i < n; ++i)
    if (v[i] == v[(i + 1) % n])
      params.fail(
          "vertices",
          "vertices " + std::to_string(i) + " and " + std::to_string((i + 1) % n) + " coincide" +
              ((i + 1) % n == 0 ? " (the polygon closes itself: do not repeat the first vertex)" : ""));
  // Newell's normal: sum of (v_i - c) x (v_i+1 - c) = twice the area times the unit normal.
  Vec3d c(0.0), lo(INFINITY), hi(-INFINITY);
  for (const Vec3d& p : v) c += p / double(n), lo = min(lo, p), hi = max(hi, p);
  Vec3d newell(0.0);
  for (size_t i = 0; i < n; ++i) newell += cross(v[i] - c, v[(i + 1) % n] - c);
  double diag = length(hi - lo);
  if (!(length(newell) > 1e-12 * diag * diag))
    params.fail("vertices", "the polygon has zero area (collinear vertices)");
  Vec3d nrm = normalize(newell);
  double tolerance = params.positive("planarity_tolerance", 1e-5) * diag;
  size_t worst = 0;
  double worstDistance = 0;
  for (size_t i = 0; i < n; ++i) {
    double dist = std::abs(dot(v[i] - c, nrm));
    if (dist > worstDistance) worstDistance = dist, worst = i;
  }
  if (worstDistance > tolerance)
    params.fail("vertices", "the polygon is not planar: vertex " + std::to_string(worst) + " is " +
                                std::to_string(worstDistance) + " from the best plane (tolerance " +
                                std::to_string(tolerance) +
                                " = planarity_tolerance x the vertices' diagonal)");
  // Simplicity, in the plane: no two non-adjacent edges meet, no edge folds back on the next.
  Vec3d e1 = normalize(v[1] - v[0] - nrm * dot(nrm, v[1] - v[0])), e2 = cross(nrm, e1);
  std::vector<Point2> q;
  for (const Vec3d& p : v) q.push_back({dot(p - c, e1), dot(p - c, e2)});
  for (size_t i = 0; i < n; ++i) {
    const Point2 &a = q[i], &b = q[(i + 1) % n], &nx = q[(i + 2) % n];
    if (cross2(a, b, nx) == 0 && (b.x - a.x) * (nx.x - b.x) + (b.y - a.y) * (nx.y - b.y) < 0)
      params.fail("vertices", "edges " + std::to_string(i) + " and " + std::to_string((i + 1) % n) +
                                  " fold back on each other: the polygon must be simple");
    for (size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
      if (segmentsMeet(a, b, q[j], q[(j + 1) % n]))
        params.fail("vertices", "edges " + std::to_string(i) + " and " + std::to_string(j) +
                                    " cross or touch: the polygon must be simple");
    }
  }
  bool angleSum = params.choice("inclusion", {"crossing", "angle_sum"}, "crossing") == "angle_sum";
  return std::make_unique<Polygon>(v, nrm, angleSum, readTransform(params, "transform"));
}

}  // namespace

LANCER_REGISTER_TYPE(Shape, "polygon", makePolygon);

}  // namespace lancer
