// "csg": constructive solid geometry, a binary tree of closed solids (the seed's 3.4.3).
//
//   {"type": "csg", "op": "difference",
//    "left":  {"type": "csg", "op": "intersection",
//              "left": {"type": "box", "min": [-1,-1,-1], "max": [1,1,1]},
//              "right": {"type": "sphere", "radius": 1.35}},
//    "right": {"type": "sphere", "center": [0,1,0], "radius": 0.5},
//    "transform": [{"rotate": [0,1,0,30]}], "material": "white"}
//
// Parameters
//   op         string, required: "union" (left or right), "intersection" (left and right),
//              "difference" (left and not right).
//   left       object, required: the first operand, any shape whose Shape::solid() exists:
//              "sphere", "box", a closed "mesh" (every edge shared by exactly two
//              triangles of opposite winding, after welding equal positions), a nested
//              "csg", or a plugin solid. Its own "transform" places it in the csg's
//              object space. It takes no material or visibility keys (the csg's apply).
//   right      object, required: the second operand, as left.
//   transform  list, optional (identity): places the whole tree, applied after the
//              operands' own transforms; any affine transform.
//   material, shading, visible_to_camera, casts_shadows, name: as for every object.
//
// How a ray is traced. The operands are not put into Embree; the csg is one Embree user
// geometry whose box is the union of the operands' boxes (union), their intersection
// (intersection), or the left box (difference). A ray that reaches it is classified
// against every leaf (Solid::crossings, in double, in the leaf's space) as an ordered
// list of inside intervals; the lists are combined bottom-up by the Roth rules (roth.h);
// the first boundary of the root's list after the ray's tMin is the hit. Its normal is the
// leaf's outward normal, reversed for surfaces of a difference's right operand (the
// inside of a drilled hole faces into the hole); shading (point, pError, uv, normals)
// comes from that leaf's crossingHit, carried through the transforms above it. Nested
// csg operands are flattened into one tree at load time, their transforms composed onto
// their leaves. Coincident faces are resolved as roth.h explains (A - A is empty,
// A u A = A, a flush cut leaves no skin).
//
// The csg is itself a Solid, so csg trees nest and other plugins can use them as operands.
// It is not sampled as an area light: its surface area is not computed, so an emitting
// material on a csg shows its emission to the rays that hit it but lights nothing.
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/geometry/solid.h"
#include "core/geometry/surface_derivatives.h"
#include "core/math/float_error.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "plugins/csg/roth.h"

namespace lancer::csg {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDoubleEps = std::numeric_limits<double>::epsilon() * 0.5;

struct Box3 {
  Vec3d lo{kInf}, hi{-kInf};
  bool empty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
};

// A leaf: its Solid, and the composed transform from its space to the csg's world.
struct Leaf {
  const Solid* solid = nullptr;
  Transform toWorld, toLeaf;
  bool identity = true;
  std::string kind;  // describe() of the shape
  Vec3d lo, hi;      // bounds in the csg's world, slightly widened: rays that miss skip the leaf
};

// A node's operand: a node index (>= 0) or a leaf ~index (< 0).
struct Node {
  Op op = Op::Union;
  int32_t left = 0, right = 0;
};

class Csg final : public Shape, public UserGeometry, public Solid {
 public:
  Csg(Op op, std::unique_ptr<Shape> left, std::unique_ptr<Shape> right, const Transform& toWorld)
      : left_(std::move(left)), right_(std::move(right)), toObject_(toWorld.inverse()), identity_(toWorld.isIdentity()) {
    nodes_.push_back({op, 0, 0});
    int32_t l = absorb(*left_, toWorld), r = absorb(*right_, toWorld);
    nodes_[0].left = l;
    nodes_[0].right = r;
    for (size_t i = 0; i < leaves_.size(); ++i) {
      Box3 b = boundsOf(~int32_t(i));
      Vec3d pad = (b.hi - b.lo) * 1e-9 + (abs(b.lo) + abs(b.hi)) * 1e-12;
      leaves_[i].lo = b.lo - pad;
      leaves_[i].hi = b.hi + pad;
    }
    bounds_ = boundsOf(0);
  }

  uint32_t attach(EmbreeScene& scene, uint32_t mask) override { return scene.addUserGeometry(this, 1, mask); }

  void bounds(uint32_t, Vec3f& lo, Vec3f& hi) const override {
    if (bounds_.empty()) {  // an empty intersection: a point box that nothing hits
      lo = hi = Vec3f(0.f);
      return;
    }
    Vec3d pad = (bounds_.hi - bounds_.lo) * 1e-7;
    lo = Vec3f(bounds_.lo - pad);
    hi = Vec3f(bounds_.hi + pad);
    for (int i = 0; i < 3; ++i) {  // and two ulps, so that rounding to float never cuts the solid
      lo[i] = nextFloatDown(nextFloatDown(lo[i]));
      hi[i] = nextFloatUp(nextFloatUp(hi[i]));
    }
  }

  bool intersect(uint32_t, const Ray& ray, RayHit& hit) const override {
    Scratch s;
    const Event* e = firstHit(ray, s.c);
    if (!e || !(float(e->c.t) < hit.t)) return false;
    hit.t = float(e->c.t);
    hit.ng = Vec3f(normalOf(*e));
    hit.u = hit.v = 0;
    return true;
  }

  bool occluded(uint32_t, const Ray& ray) const override {
    Scratch s;
    const Event* e = firstHit(ray, s.c);
    return e && float(e->c.t) < ray.tMax;
  }

  SurfaceHit surfaceHit(const Ray& ray, const RayHit& hit) const override {
    Scratch s;
    const Event* e = firstHit(ray, s.c);
    if (!e) {  // cannot happen for a hit this shape reported; degrade gracefully
      SurfaceHit h;
      h.p = ray.origin + ray.direction * hit.t;
      h.pError = abs(h.p) * gamma(8);
      float len = length(hit.ng);
      h.ng = h.ns = len > 0 ? hit.ng / len : Vec3f(0, 1, 0);
      return h;
    }
    return hitOf(Vec3d(ray.origin), Vec3d(ray.direction), *e);
  }

  // The boundary's area is not computed: an emitting csg is seen (its emission where rays
  // hit it) but lights nothing through light sampling; a zero normal makes every sample
  // face away from every point, so the area light adds exactly zero.
  float area() const override { return 0; }
  SurfaceSample sampleArea(Vec2f, float) const override {
    SurfaceSample s;
    s.p = Vec3f(bounds_.empty() ? Vec3d(0.0) : (bounds_.lo + bounds_.hi) * 0.5);
    return s;
  }
  const Solid* solid() const override { return this; }
  const UserGeometry* userGeometry() const override { return this; }
  uint32_t userPrimitiveCount() const override { return 1; }
  std::string describe() const override {
    static const char* names[] = {"union", "intersection", "difference"};
    return std::string("csg ") + names[int(nodes_[0].op)] + " (" + std::to_string(leaves_.size()) +
           " leaves, " + std::to_string(nodes_.size()) + " operations)";
  }

  // --- Solid ---------------------------------------------------------------------------
  void crossings(const Vec3d& origin, const Vec3d& direction, double tMin, double tMax,
                 std::vector<Crossing>& out) const override {
    Scratch s;
    classify(0, origin, direction, tMin, s.c);
    for (const Event& e : s.c.events) {
      if (!(e.c.t > tMin && e.c.t < tMax)) continue;
      Crossing c;
      c.t = e.c.t;
      c.entering = e.entering;
      c.normal = normalOf(e);
      c.primId = e.c.primId;
      c.uv = e.c.uv;
      out.push_back(c);
    }
  }

  void solidBounds(Vec3d& lower, Vec3d& upper) const override {
    lower = bounds_.lo;
    upper = bounds_.hi;
  }

  SurfaceHit crossingHit(const Vec3d& origin, const Vec3d& direction, const Crossing& c) const override {
    // Classify again from just before c.t and take the event at exactly c.t (t is copied,
    // never recomputed, so equality is exact), else the nearest one.
    Scratch s;
    double tMin = c.t - 1e-6 * (std::abs(c.t) + scaleOf(origin, direction));
    classify(0, origin, direction, tMin, s.c);
    const Event* best = nullptr;
    for (const Event& e : s.c.events) {
      if (e.c.t == c.t && e.entering == c.entering) {
        best = &e;
        break;
      }
      if (!best || std::abs(e.c.t - c.t) < std::abs(best->c.t - c.t)) best = &e;
    }
    if (best) return hitOf(origin, direction, *best);
    SurfaceHit h;  // not a crossing of this csg: the point on the ray, with c's normal
    h.p = Vec3f(origin + direction * c.t);
    h.pError = abs(h.p) * gamma(8);
    h.ng = h.ns = Vec3f(c.normal);
    h.uv = c.uv;
    return h;
  }

  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<Leaf>& leaves() const { return leaves_; }

 private:
  // Adds an operand built in this csg's object space; returns its reference.
  int32_t absorb(const Shape& shape, const Transform& toWorld) {
    if (const auto* child = dynamic_cast<const Csg*>(&shape)) {
      int32_t nodeBase = int32_t(nodes_.size()), leafBase = int32_t(leaves_.size());
      auto remap = [&](int32_t ref) { return ref >= 0 ? ref + nodeBase : ~(~ref + leafBase); };
      for (const Node& n : child->nodes()) nodes_.push_back({n.op, remap(n.left), remap(n.right)});
      for (const Leaf& leaf : child->leaves()) addLeaf(leaf.solid, toWorld * leaf.toWorld, leaf.kind);
      return nodeBase;
    }
    addLeaf(shape.solid(), toWorld, shape.describe());
    return ~int32_t(leaves_.size() - 1);
  }

  void addLeaf(const Solid* solid, const Transform& toWorld, const std::string& kind) {
    Leaf leaf;
    leaf.solid = solid;
    leaf.toWorld = toWorld;
    leaf.toLeaf = toWorld.inverse();
    leaf.identity = toWorld.isIdentity();
    leaf.kind = kind;
    leaves_.push_back(std::move(leaf));
  }

  Box3 boundsOf(int32_t ref) const {
    Box3 b;
    if (ref < 0) {
      const Leaf& leaf = leaves_[~ref];
      Vec3d lo, hi;
      leaf.solid->solidBounds(lo, hi);
      for (int c = 0; c < 8; ++c) {
        Vec3d p = leaf.toWorld.point(Vec3d(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z));
        b.lo = min(b.lo, p);
        b.hi = max(b.hi, p);
      }
      return b;
    }
    const Node& n = nodes_[ref];
    Box3 l = boundsOf(n.left), r = boundsOf(n.right);
    if (n.op == Op::Difference) return l;
    if (n.op == Op::Union) {
      if (l.empty()) return r;
      if (r.empty()) return l;
      return {min(l.lo, r.lo), max(l.hi, r.hi)};
    }
    if (l.empty() || r.empty()) return b;
    return {max(l.lo, r.lo), min(l.hi, r.hi)};
  }

  static double scaleOf(const Vec3d& o, const Vec3d& d) {
    return maxComponent(abs(o)) / maxComponent(abs(d));
  }

  // The Roth diagram of the subtree `ref` along o + t d, t > tMin.
  void classify(int32_t ref, const Vec3d& o, const Vec3d& d, double tMin, Classification& out) const {
    if (ref < 0) return classifyLeaf(uint32_t(~ref), o, d, tMin, out);
    const Node& n = nodes_[ref];
    Scratch a, b;
    classify(n.left, o, d, tMin, a.c);
    // Intersection and difference are empty where the left operand is.
    if (n.op != Op::Union && !a.c.inside && a.c.events.empty()) {
      out.inside = false;
      out.events.clear();
      return;
    }
    classify(n.right, o, d, tMin, b.c);
    combine(n.op, a.c, b.c, out);
  }

  void classifyLeaf(uint32_t index, const Vec3d& o, const Vec3d& d, double tMin, Classification& out) const {
    const Leaf& leaf = leaves_[index];
    out.events.clear();
    out.inside = false;
    if (!reaches(leaf, o, d, tMin)) return;  // no crossing after tMin, and not inside at tMin
    Vec3d lo = leaf.identity ? o : leaf.toLeaf.point(o), ld = leaf.identity ? d : leaf.toLeaf.vector(d);
    out.scratch.clear();
    leaf.solid->crossings(lo, ld, tMin, kInf, out.scratch);
    out.inside = !out.scratch.empty() && !out.scratch.front().entering;
    double scale = scaleOf(lo, ld), dLen = length(ld);
    bool state = out.inside;
    for (const Crossing& c : out.scratch) {
      if (c.entering == state || !std::isfinite(c.t)) continue;  // keep the list alternating
      state = c.entering;
      Event e;
      e.c = c;
      e.leaf = index;
      e.entering = c.entering;
      double cosTheta = std::abs(dot(ld, c.normal)) / dLen;
      e.tol = 64 * kDoubleEps * (std::abs(c.t) + scale) / std::max(cosTheta, 1e-3);
      out.events.push_back(e);
    }
  }

  // Whether o + t d, t > tMin, meets the leaf's box (Kajiya's slabs).
  static bool reaches(const Leaf& leaf, const Vec3d& o, const Vec3d& d, double tMin) {
    double t0 = tMin, t1 = kInf;
    for (int i = 0; i < 3; ++i) {
      if (d[i] == 0) {
        if (o[i] < leaf.lo[i] || o[i] > leaf.hi[i]) return false;
        continue;
      }
      double ta = (leaf.lo[i] - o[i]) / d[i], tb = (leaf.hi[i] - o[i]) / d[i];
      t0 = std::max(t0, std::min(ta, tb));
      t1 = std::min(t1, std::max(ta, tb));
      if (t0 > t1) return false;
    }
    return true;
  }

  // The first boundary after the ray's tMin, or null.
  const Event* firstHit(const Ray& ray, Classification& c) const {
    classify(0, Vec3d(ray.origin), Vec3d(ray.direction), double(ray.tMin), c);
    for (const Event& e : c.events)
      if (float(e.c.t) > ray.tMin) return &e;  // Embree keeps t as a float
    return nullptr;
  }

  // The event's unit normal in world space, outward for the csg.
  Vec3d normalOf(const Event& e) const {
    const Leaf& leaf = leaves_[e.leaf];
    Vec3d n = leaf.identity ? e.c.normal : normalize(leaf.toWorld.normal(e.c.normal));
    return e.flipped ? -n : n;
  }

  SurfaceHit hitOf(const Vec3d& o, const Vec3d& d, const Event& e) const {
    const Leaf& leaf = leaves_[e.leaf];
    SurfaceHit s;
    if (leaf.identity) {
      s = leaf.solid->crossingHit(o, d, e.c);
    } else {
      s = leaf.solid->crossingHit(leaf.toLeaf.point(o), leaf.toLeaf.vector(d), e.c);
      // The leaf's point, with its error box, carried to world space: the error box maps
      // through |M|, then the double evaluation and the rounding to float add theirs.
      const auto& m = leaf.toWorld.matrix();
      Vec3d pl(s.p), el(s.pError), pw = leaf.toWorld.point(pl);
      Vec3f p(pw), err;
      for (int i = 0; i < 3; ++i) {
        double sum = 0, mag = std::abs(m[4 * i + 3]);
        for (int j = 0; j < 3; ++j) {
          sum += std::abs(m[4 * i + j]) * el[j];
          mag += std::abs(m[4 * i + j]) * std::abs(pl[j]);
        }
        err[i] = float(sum + 4 * kDoubleEps * mag) * (1 + 2 * kMachineEpsilon);
      }
      s.p = p;
      s.pError = err + abs(p) * gamma(2);
      s.ng = Vec3f(normalize(leaf.toWorld.normal(Vec3d(s.ng))));
      Vec3d ns = leaf.toWorld.normal(Vec3d(s.ns));
      // Tangents are vectors: they map by M. The unit shading normal is m / |m| with
      // m = N ns_leaf (N the inverse transpose), so dns = (N dns_leaf - ns (ns . N dns_leaf)) / |m|,
      // negated where it is turned to ng's side (faceForward).
      s.dpdu = Vec3f(leaf.toWorld.vector(Vec3d(s.dpdu)));
      s.dpdv = Vec3f(leaf.toWorld.vector(Vec3d(s.dpdv)));
      if (length(ns) > 0) {
        Vec3d dndu = unitVectorDerivative(ns, leaf.toWorld.normal(Vec3d(s.dndu)));
        Vec3d dndv = unitVectorDerivative(ns, leaf.toWorld.normal(Vec3d(s.dndv)));
        Vec3f unit(normalize(ns));
        bool turned = dot(unit, s.ng) < 0;
        s.ns = turned ? -unit : unit;
        s.dndu = Vec3f(turned ? -dndu : dndu);
        s.dndv = Vec3f(turned ? -dndv : dndv);
      } else {
        s.ns = s.ng;
        s.dndu = s.dndv = Vec3f(0.f);
      }
    }
    // Solid textures see the csg's own object space (the scene's map from world vectors
    // to object space is the csg's transform), not the leaf's.
    if (!leaf.identity) s.objectP = identity_ ? s.p : Vec3f(toObject_.point(Vec3d(s.p)));
    // The inside of a difference's right operand: both normals reversed, so are their
    // derivatives; the tangents stay (the parameterisation is the leaf's).
    if (e.flipped) {
      s.ng = -s.ng;
      s.ns = -s.ns;
      s.dndu = -s.dndu;
      s.dndv = -s.dndv;
    }
    return s;
  }

  std::unique_ptr<Shape> left_, right_;  // own the leaves (and nested csg nodes)
  std::vector<Node> nodes_;              // nodes_[0] is this csg's root
  std::vector<Leaf> leaves_;
  Transform toObject_;  // world to the csg's own object space
  bool identity_ = true;
  Box3 bounds_;
};

std::unique_ptr<Shape> operand(const Params& params, const std::string& key, BuildContext& context) {
  Params p = params.object(key);
  std::unique_ptr<Shape> shape = context.create<Shape>(TypeCategory::Shape, p);
  if (!shape->solid())
    p.fail("", "'" + p.string("type") + "' (" + shape->describe() +
                   ") is not a closed solid and cannot be a csg operand; operands are shapes with a Solid "
                   "view: sphere, box, closed mesh (every edge shared by two triangles of opposite winding), "
                   "csg, and closed plugin shapes");
  return shape;
}

std::unique_ptr<Shape> makeCsg(const Params& params, BuildContext& context) {
  std::string opName = params.string("op");
  Op op;
  if (opName == "union")
    op = Op::Union;
  else if (opName == "intersection")
    op = Op::Intersection;
  else if (opName == "difference")
    op = Op::Difference;
  else
    params.fail("op", "expected one of 'union', 'intersection', 'difference', got '" + opName + "'");
  std::unique_ptr<Shape> left = operand(params, "left", context);
  std::unique_ptr<Shape> right = operand(params, "right", context);
  Transform toWorld = readTransform(params, "transform");
  if (toWorld.determinant() == 0) params.fail("transform", "the transform is singular");
  return std::make_unique<Csg>(op, std::move(left), std::move(right), toWorld);
}

}  // namespace

LANCER_REGISTER_TYPE(Shape, "csg", makeCsg);

}  // namespace lancer::csg
