// "octree": Glassner's octree (1984; section 3.4.4.3 of the seed) with two traversals.
//
//   "accelerator": {"type": "octree", "traversal": "parametric", "max_depth": 12, "max_per_leaf": 8}
//
// traversal     "glassner": the seed's loop: Q := the ray's first point in the octree;
//               repeat { find the voxel containing Q (descending from the root);
//               intersect its objects; if no hit inside the voxel, Q := a point in the
//               next voxel: the exit point P_s of the current voxel moved by L/2 along
//               the ray, L the side of the smallest voxel }.
//               "parametric" (default): Revelles, Urena and Lastra (2000): a top-down
//               recursion that carries the ray parameters at the node's slab planes and
//               their midplanes and steps from child to child by comparing them; no
//               point is ever located and nothing is stepped over.
// max_depth     1 to 20 (default 12); max_per_leaf: subdivide voxels with more (default 8),
//               unless the eight children would hold more than four times the references.
// glassner_robust  true (default): the L/2 step with two repairs and one limit. (1) The
//               voxel found must begin where the previous one ended; if it begins later,
//               a voxel was stepped over (the ray clips its edge or corner for less than
//               L/2) and the step is bisected until it lands in the right one. (2) If Q
//               rounds back into a voxel already left, the step is doubled. (3) Voxels are
//               not subdivided below 16 ulps of the scene's largest coordinate, so that
//               L/2 always moves Q. false: the seed's step as is, and only a guard that
//               ends the walk when Q stops moving (the tests show what it misses).
// bounds        [x0, y0, z0, x1, y1, z1]: the root voxel (default: the scene's bounds
//               made a cube, slightly enlarged); must contain every primitive.
//
// The epsilon of the L/2 step. The step must (1) leave the current voxel: P_s + (L/2) d
// must round to a point beyond the exit plane, so L/2 must exceed the rounding of the
// coordinates (an ulp of |P_s|: at 1e5, 0.008; a deep octree far from the origin fails
// this) -- when it does not, the step is doubled; and (2) not leave the next voxel: the
// ray may cross the next voxel for any length down to zero near its edges and corners,
// so no fixed step is safe, L/2 included. The gap check repairs (2); the parametric
// traversal has neither problem. Each voxel registers the primitives that touch it
// enlarged by SceneGeometry::cellMargin(), so that a voxel skipped for a sliver below
// the rounding of the walk is covered by its neighbours.
#include <tbb/parallel_for.h>

#include <memory>

#include "core/error.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/scene/scene.h"
#include "plugins/accel/common.h"

namespace lancer::accel {

namespace {

constexpr uint32_t kLeafBit = 0x80000000u;

struct OctNode {
  uint32_t a;  // inner: index of the first of 8 children; leaf: kLeafBit | count
  uint32_t b;  // leaf: first reference
  bool leaf() const { return a & kLeafBit; }
  uint32_t count() const { return a & ~kLeafBit; }
};

struct Tree {
  std::vector<OctNode> nodes;
  std::vector<uint32_t> refs;
  int depth = 0;
};

struct OctreeSettings {
  bool parametric = true;
  bool robust = true;  // glassner: the repairs above
  int maxDepth = 12;
  int maxPerLeaf = 8;
  bool hasBounds = false;
  Box bounds;
};

inline int childOf(const Vec3f& q, const Vec3f& mid) {
  return (q.x >= mid.x ? 1 : 0) | (q.y >= mid.y ? 2 : 0) | (q.z >= mid.z ? 4 : 0);
}
inline void childBox(int c, const Vec3f& lo, const Vec3f& hi, const Vec3f& mid, Vec3f& clo, Vec3f& chi) {
  for (int a = 0; a < 3; ++a) {
    bool upper = c & (1 << a);
    clo[a] = upper ? mid[a] : lo[a];
    chi[a] = upper ? hi[a] : mid[a];
  }
}
inline Vec3f midpoint(const Vec3f& lo, const Vec3f& hi) {
  return (lo + hi) * 0.5f;
}

class Octree final : public Accelerator {
 public:
  explicit Octree(const OctreeSettings& s) : s_(s), id_(newAcceleratorId()) {}

  void build(const Scene& scene) override {
    g_ = SceneGeometry::gather(scene, "octree");
    tree_ = Tree();
    if (g_.prims.empty()) return;
    margin_ = g_.cellMargin();
    if (s_.hasBounds) {
      lo_ = s_.bounds.lo;
      hi_ = s_.bounds.hi;
      for (int a = 0; a < 3; ++a)
        if (g_.sceneBounds.lo[a] < lo_[a] || g_.sceneBounds.hi[a] > hi_[a])
          throw Error("octree: bounds do not contain the scene's primitives");
    } else {
      Vec3f c = g_.sceneBounds.center();
      float half = 0.5f * maxComponent(g_.sceneBounds.extent());
      half = half * (1 + 1e-5f) + 4 * margin_;
      lo_ = c - Vec3f(half);
      hi_ = c + Vec3f(half);
      for (int a = 0; a < 3; ++a) {  // rounding of c +- half must still contain the scene
        while (lo_[a] > g_.sceneBounds.lo[a]) lo_[a] = nextFloatDown(lo_[a]);
        while (hi_[a] < g_.sceneBounds.hi[a]) hi_[a] = nextFloatUp(hi_[a]);
      }
    }
    float big = std::max(maxComponent(abs(lo_)), maxComponent(abs(hi_)));
    ulp_ = nextFloatUp(big) - big;
    std::vector<uint32_t> all(g_.prims.size());
    for (size_t i = 0; i < all.size(); ++i) all[i] = uint32_t(i);
    tree_.nodes.resize(1);
    buildInto(tree_, 0, lo_, hi_, all, 0);
    // L: the side of the smallest voxel.
    Vec3f e = hi_ - lo_;
    smallest_ = std::ldexp(std::min(e.x, std::min(e.y, e.z)), -tree_.depth);
    if (!(smallest_ > 0)) smallest_ = maxComponent(e) * std::ldexp(1.0f, -tree_.depth);
  }

  bool intersect(const Ray& ray, RayHit& hit) const override {
    if (tree_.nodes.empty()) return false;
    RayData r(ray);
    HitRecord best;
    best.t = ray.tMax;
    Walk w;
    if (!start(r, ray.tMax, w)) return false;
    Mailbox& mb = Mailbox::begin(id_, g_.prims.size());
    if (s_.parametric) {
      float t0[3], t1[3];
      rootParameters(w, t0, t1);
      parametric<false>(ray, r, w, mb, best, 0, lo_, hi_, t0, t1);
    } else {
      glassner<false>(ray, r, w, mb, best);
    }
    if (!best.found()) return false;
    fillHit(best, g_.prims[best.prim], hit);
    return true;
  }

  bool occluded(const Ray& ray) const override {
    if (tree_.nodes.empty()) return false;
    RayData r(ray);
    HitRecord best;  // unused except as the walk's end
    best.t = ray.tMax;
    Walk w;
    if (!start(r, ray.tMax, w)) return false;
    Mailbox& mb = Mailbox::begin(id_, g_.prims.size());
    if (s_.parametric) {
      float t0[3], t1[3];
      rootParameters(w, t0, t1);
      return parametric<true>(ray, r, w, mb, best, 0, lo_, hi_, t0, t1);
    }
    return glassner<true>(ray, r, w, mb, best);
  }

  std::string describe() const override {
    size_t bytes = tree_.nodes.size() * sizeof(OctNode) + tree_.refs.size() * sizeof(uint32_t) +
                   g_.prims.size() * sizeof(Primitive) + g_.userByGeom.size() * sizeof(void*);
    size_t leaves = 0;
    for (const OctNode& n : tree_.nodes) leaves += n.leaf();
    return std::string("octree (") +
           (s_.parametric ? "parametric" : (s_.robust ? "glassner" : "glassner as in the seed")) +
           ", max_depth " + std::to_string(s_.maxDepth) + ", max_per_leaf " + std::to_string(s_.maxPerLeaf) +
           "): " + std::to_string(g_.prims.size()) + " primitives, " + std::to_string(tree_.nodes.size()) +
           " nodes, " + std::to_string(leaves) + " leaves, " + std::to_string(tree_.refs.size()) +
           " references, depth " + std::to_string(tree_.depth) + ", " + bytesText(bytes);
  }

 private:
  // ---- build ----

  void buildInto(Tree& out, uint32_t index, const Vec3f& lo, const Vec3f& hi, std::vector<uint32_t>& prims,
                 int depth) const {
    out.depth = std::max(out.depth, depth);
    auto makeLeaf = [&] {
      out.nodes[index] = {kLeafBit | uint32_t(prims.size()), uint32_t(out.refs.size())};
      out.refs.insert(out.refs.end(), prims.begin(), prims.end());
    };
    if (prims.size() <= size_t(s_.maxPerLeaf) || depth >= s_.maxDepth) return makeLeaf();
    if (!s_.parametric && s_.robust) {  // L/2 of the children must move Q: 16 ulps at least
      Vec3f e = hi - lo;
      float childSide = 0.5f * std::min(e.x, std::min(e.y, e.z));
      if (0.5f * childSide < 16 * ulp_) return makeLeaf();
    }
    Vec3f mid = midpoint(lo, hi);
    std::vector<uint32_t> lists[8];
    classify(prims, lo, hi, mid, lists);
    // Subdividing pays only if it separates: not when the children together hold more
    // than four times the references (most primitives span most children, as long thin
    // ones do when the voxels get small), which would multiply memory by up to 8 a level.
    size_t sum = 0;
    for (auto& l : lists) sum += l.size();
    if (sum > 4 * prims.size()) return makeLeaf();
    prims = {};
    uint32_t first = uint32_t(out.nodes.size());
    out.nodes.resize(first + 8);
    out.nodes[index] = {first, 0};
    if (sum > 20000) {
      Tree sub[8];
      tbb::parallel_for(0, 8, [&](int c) {
        Vec3f clo, chi;
        childBox(c, lo, hi, mid, clo, chi);
        sub[c].nodes.resize(1);
        buildInto(sub[c], 0, clo, chi, lists[c], depth + 1);
      });
      for (int c = 0; c < 8; ++c) splice(out, first + c, sub[c]);
    } else {
      for (int c = 0; c < 8; ++c) {
        Vec3f clo, chi;
        childBox(c, lo, hi, mid, clo, chi);
        buildInto(out, first + c, clo, chi, lists[c], depth + 1);
      }
    }
  }

  // Appends sub (whose node 0 becomes out.nodes[at]).
  static void splice(Tree& out, uint32_t at, const Tree& sub) {
    uint32_t base = uint32_t(out.nodes.size()), refBase = uint32_t(out.refs.size());
    auto relocate = [&](OctNode n) {
      if (n.leaf())
        n.b += refBase;
      else
        n.a = base + n.a - 1;
      return n;
    };
    out.nodes[at] = relocate(sub.nodes[0]);
    for (size_t k = 1; k < sub.nodes.size(); ++k) out.nodes.push_back(relocate(sub.nodes[k]));
    out.refs.insert(out.refs.end(), sub.refs.begin(), sub.refs.end());
    out.depth = std::max(out.depth, sub.depth);
  }

  // The children each primitive touches (voxels enlarged by the margin).
  void classify(const std::vector<uint32_t>& prims, const Vec3f& lo, const Vec3f& hi, const Vec3f& mid,
                std::vector<uint32_t> lists[8]) const {
    Vec3f clo[8], chi[8];
    for (int c = 0; c < 8; ++c) {
      childBox(c, lo, hi, mid, clo[c], chi[c]);
      clo[c] = clo[c] - Vec3f(margin_);
      chi[c] = chi[c] + Vec3f(margin_);
    }
    auto run = [&](size_t begin, size_t end, std::vector<uint32_t>* out) {
      for (size_t k = begin; k < end; ++k) {
        uint32_t i = prims[k];
        for (int c = 0; c < 8; ++c)
          if (primitiveOverlapsBox(g_, i, clo[c], chi[c])) out[c].push_back(i);
      }
    };
    if (prims.size() < 50000) return run(0, prims.size(), lists);
    constexpr int kChunks = 16;
    std::vector<uint32_t> parts[kChunks][8];
    tbb::parallel_for(0, kChunks, [&](int k) {
      run(prims.size() * k / kChunks, prims.size() * (k + 1) / kChunks, parts[k]);
    });
    for (int c = 0; c < 8; ++c)
      for (int k = 0; k < kChunks; ++k)
        lists[c].insert(lists[c].end(), parts[k][c].begin(), parts[k][c].end());
  }

  // ---- traversal ----

  // The part of the ray inside the root: [t0, t1] in the ray's own parameter, and a copy
  // of the ray data based at the entry point (the walk's origin), so that the planes'
  // parameters are computed from a nearby point whatever the ray's origin.
  struct Walk {
    RayData r{Ray{}};
    float t0 = 0, t1 = 0;  // global parameters
    ExitTolerance tol{0};
  };

  bool start(const RayData& r, float tMax, Walk& w) const {
    float t0, t1;
    if (!intersectBox(r, lo_, hi_, r.tMin, tMax, t0, t1)) return false;
    w.r = r;
    w.t0 = t0;
    w.t1 = t1;
    if (t0 > 0) w.r.o = r.o + r.d * t0;
    w.tol = exitTolerance(g_, r.d);
    return true;
  }

  void rootParameters(const Walk& w, float t0[3], float t1[3]) const {
    for (int a = 0; a < 3; ++a) {
      float nearPlane = w.r.sign[a] ? hi_[a] : lo_[a], farPlane = w.r.sign[a] ? lo_[a] : hi_[a];
      t0[a] = (nearPlane - w.r.o[a]) * w.r.inv[a];
      t1[a] = (farPlane - w.r.o[a]) * w.r.inv[a];
      if (std::isnan(t0[a])) t0[a] = -kInf;  // in the plane of a face, parallel to it
      if (std::isnan(t1[a])) t1[a] = kInf;
    }
  }

  // Tests the leaf's primitives. Closest hit: returns true when the walk may stop (the
  // hit lies inside this voxel, up to the tolerance). Any hit: true on a hit.
  template <bool Any>
  bool visitLeaf(const Ray& ray, const RayData& r, const Walk& w, const OctNode& n, Mailbox& mb,
                 HitRecord& best, float exitGlobal) const {
    const uint32_t* refs = &tree_.refs[n.b];
    for (uint32_t k = 0; k < n.count(); ++k) {
      uint32_t i = refs[k];
      if (!mb.first(i)) continue;
      if constexpr (Any) {
        if (occludedPrimitive(r, ray, g_.prims[i], g_, ray.tMax)) return true;
      } else {
        intersectPrimitive(r, ray, g_.prims[i], i, g_, best);
      }
    }
    if constexpr (Any) return false;
    return best.found() && best.t <= exitGlobal - w.tol.tol(exitGlobal);
  }

  // Revelles et al.: t0, t1 are the parameters (local to the walk's origin) of the near
  // and far planes of the node per axis, in the ray's direction.
  template <bool Any>
  bool parametric(const Ray& ray, const RayData& r, const Walk& w, Mailbox& mb, HitRecord& best,
                  uint32_t index, const Vec3f& lo, const Vec3f& hi, const float t0[3],
                  const float t1[3]) const {
    float enter = std::max(t0[0], std::max(t0[1], t0[2]));
    float exit = std::min(t1[0], std::min(t1[1], t1[2]));
    if (exit < enter) return false;
    if (exit < -w.tol.absolute) return false;                     // behind the walk's start
    if (w.t0 + enter > best.t + w.tol.tol(best.t)) return false;  // beyond the closest hit
    const OctNode& n = tree_.nodes[index];
    if (n.leaf()) return visitLeaf<Any>(ray, r, w, n, mb, best, w.t0 + exit);
    Vec3f mid = midpoint(lo, hi);
    float tm[3];
    for (int a = 0; a < 3; ++a) {
      tm[a] = (mid[a] - w.r.o[a]) * w.r.inv[a];
      if (std::isnan(tm[a])) tm[a] = -kInf;  // in the midplane: the far half
    }
    // The first child: past every midplane crossed before the entry.
    int bits = 0;  // 1 per axis: the far half along that axis
    for (int a = 0; a < 3; ++a)
      if (tm[a] < enter) bits |= 1 << a;
    const int flip = w.r.sign[0] | (w.r.sign[1] << 1) | (w.r.sign[2] << 2);
    for (;;) {
      float c0[3], c1[3];
      for (int a = 0; a < 3; ++a) {
        bool far = bits & (1 << a);
        c0[a] = far ? tm[a] : t0[a];
        c1[a] = far ? t1[a] : tm[a];
      }
      int child = bits ^ flip;
      Vec3f clo, chi;
      childBox(child, lo, hi, mid, clo, chi);
      if (parametric<Any>(ray, r, w, mb, best, n.a + child, clo, chi, c0, c1)) return true;
      // The next child: across the plane the ray leaves this one by.
      int axis = c1[0] <= c1[1] ? (c1[0] <= c1[2] ? 0 : 2) : (c1[1] <= c1[2] ? 1 : 2);
      if (bits & (1 << axis)) return false;  // leaves the parent
      bits |= 1 << axis;
    }
  }

  // The leaf containing q (on a midplane: the upper child), with its box.
  uint32_t locate(const Vec3f& q, Vec3f& lo, Vec3f& hi) const {
    lo = lo_;
    hi = hi_;
    uint32_t index = 0;
    while (!tree_.nodes[index].leaf()) {
      Vec3f mid = midpoint(lo, hi);
      int c = childOf(q, mid);
      Vec3f clo, chi;
      childBox(c, lo, hi, mid, clo, chi);
      lo = clo;
      hi = chi;
      index = tree_.nodes[index].a + c;
    }
    return index;
  }

  // The seed's loop. Parameters are local to the walk's origin.
  template <bool Any>
  bool glassner(const Ray& ray, const RayData& r, const Walk& w, Mailbox& mb, HitRecord& best) const {
    const float end = w.t1 - w.t0;
    const float step = 0.5f * smallest_ / length(r.d);  // L/2 along the ray, in t
    float prevExit = 0;
    bool firstVoxel = true;
    for (int guard = 0; guard < (1 << 24); ++guard) {
      // Find the voxel past prevExit: at prevExit + L/2, repaired if needed.
      struct Probe {
        uint32_t index;
        Vec3f lo, hi;
        float enter, exit;
      } v;
      auto probe = [&](float s) {
        Vec3f q = w.r.o + w.r.d * (prevExit + s);
        for (int a = 0; a < 3; ++a) q[a] = std::clamp(q[a], lo_[a], hi_[a]);
        Probe p;
        p.index = locate(q, p.lo, p.hi);
        p.enter = entryOfBox(w.r, p.lo, p.hi);
        p.exit = exitOfBox(w.r, p.lo, p.hi);
        return p;
      };
      if (firstVoxel) {
        v = probe(0);
      } else {
        float s = step, sLow = 0;
        v = probe(s);
        int tries = 0;
        // Q rounded back into a voxel already left: step further.
        while (s_.robust && !(v.exit > prevExit) && tries++ < 64) {
          sLow = s;
          s *= 2;
          v = probe(s);
        }
        // Stepped over a voxel (it begins after the last one ended): bisect the step
        // between a point known to be in the old voxel and one known to be past the gap.
        if (s_.robust && v.exit > prevExit && v.enter > prevExit) {
          float sHigh = s;
          while (tries++ < 64) {
            float mid = 0.5f * (sLow + sHigh);
            if (prevExit + mid == prevExit + sLow || prevExit + mid == prevExit + sHigh)
              break;  // below rounding
            Probe m = probe(mid);
            if (!(m.exit > prevExit)) {
              sLow = mid;
            } else {
              v = m;
              sHigh = mid;
              if (!(m.enter > prevExit)) break;  // the voxel that follows the last one
            }
          }
        }
      }
      uint32_t index = v.index;
      float vExit = v.exit;
      firstVoxel = false;
      if (!(vExit > prevExit) && guard > 0) return Any ? false : best.found();  // no progress possible
      const OctNode& n = tree_.nodes[index];
      if (visitLeaf<Any>(ray, r, w, n, mb, best, w.t0 + vExit)) return true;
      if (!(vExit < end)) break;  // left the octree (or the ray's end)
      prevExit = vExit;
      if (w.t0 + prevExit > best.t + w.tol.tol(best.t)) break;  // the next voxel lies beyond the closest hit
    }
    return false;
  }

  OctreeSettings s_;
  uint64_t id_;
  SceneGeometry g_;
  Tree tree_;
  Vec3f lo_, hi_;
  float margin_ = 0, smallest_ = 0, ulp_ = 0;
};

std::unique_ptr<Accelerator> makeOctree(const Params& p, BuildContext&) {
  OctreeSettings s;
  s.parametric = p.choice("traversal", {"glassner", "parametric"}, "parametric") == "parametric";
  s.robust = p.boolean("glassner_robust", true);
  s.maxDepth = p.integer("max_depth", 12, 1);
  if (s.maxDepth > 20) p.fail("max_depth", "expected at most 20, got " + std::to_string(s.maxDepth));
  s.maxPerLeaf = p.integer("max_per_leaf", 8, 1);
  s.hasBounds = readBoundsParameter(p, s.bounds);
  return std::make_unique<Octree>(s);
}

}  // namespace

}  // namespace lancer::accel

namespace lancer {
LANCER_REGISTER_TYPE(Accelerator, "octree", accel::makeOctree);
}
