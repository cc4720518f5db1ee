// "bezier_patch": bicubic Bezier patches, intersected by Whitted's recursive bounding
// spheres (the seed's 3.4.2.7) followed by a Newton refinement of (u, v, t).
//
//   {"type": "bezier_patch", "file": "data/teapot.patches",
//    "max_sphere_radius": 0.05, "max_depth": 8, "newton": true,
//    "transform": [{"rotate": [1, 0, 0, -90]}]}
//
// Parameters
//   patches            list of patches, each a list of 16 control points [x, y, z], row by row:
//                      u runs along a row of 4, the 4 rows advance in v (points 0, 3, 12, 15
//                      are the corners at (u,v) = (0,0), (1,0), (0,1), (1,1)); the normal is
//                      dP/du x dP/dv (the Newell files' order: out of the teapot). Exclusive
//                      with `file`.
//   file               a Newell tea-set patch file (docs/geometry.md, patch_file.h), relative to
//                      the scene. Exclusive with `patches`.
//   max_sphere_radius  (0.05) the subdivision stops at a sub-patch whose bounding sphere's radius
//                      is at most this fraction of its whole patch's bounding-sphere radius.
//   max_depth          (8, 0..10) the subdivision stops at this depth whatever the radius
//                      (depth d has 4^d sub-patches of parameter size 2^-d).
//   newton             (true) refine each leaf sphere hit by Newton's method; false reports the
//                      sphere-hit estimate (the ray point nearest the leaf sphere's centre, the
//                      leaf's centre parameters): the accuracy is then the leaf radius.
//   transform          placement (any affine transform: a Bezier patch maps to one).
//
// How it works. At load each patch is split by de Casteljau at u, v = 1/2 into four
// sub-patches, recursively, down to the stopping rule above; every node of that quadtree
// keeps a sphere around its 16 control points (the sub-patch lies in their convex hull). A
// ray then only traverses: it descends into the children of every node whose sphere it
// crosses within (tMin, closest hit so far), nearest first, and at a leaf starts Newton
// from the leaf's centre parameters and the ray parameter of the point nearest the
// sphere's centre. Newton is clamped to the leaf's parameter square (widened by a quarter
// leaf) and a hit is accepted only if it converges there: every true intersection lies in
// some leaf whose sphere the ray crosses, and Newton started that close converges to it.
// Sides of the square on a collapsed edge of the patch (the teapot's knob and bottom) are
// approached instead of clamped onto, where the Jacobian is singular (bezier.h). Shadow rays
// stop at the first accepted root. All of this is in double, relative to the patch's
// bounding-sphere centre, so a patch 1e5 units from the origin is intersected as accurately
// as one at the origin. Embree carries float (u, v, t): surfaceHit polishes them in double.
// Normals: dP/du x dP/dv, with the limit-normal fallback of bezier::normal at collapsed edges.
//
// Error bound of the hit point (pError). The reported point is P(u, v) evaluated in double
// at the refined parameters and rounded to float. It lies on the patch whatever the error of
// (u, v) -- that error only slides the point along the surface, as barycentrics do on a
// triangle -- so its distance from the surface is the evaluation error (backward stable,
// below 32 eps_d (max|Pij| + |p|)) plus the rounding to float (half an ulp, |p| gamma(1)).
// A floor of 1e-11 patch radii is added so that Newton's own residual (its stopping
// tolerance is 8e-15 radii plus 1e-15 of the ray origin's distance) can never put the
// root of a spawned ray on the wrong side of its origin. With `newton: false` the point
// is on the ray, not on the patch, and pError is the leaf sphere's radius.
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/geometry/shape.h"
#include "core/geometry/surface_derivatives.h"
#include "core/math/float_error.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "plugins/patches/bezier.h"
#include "plugins/patches/patch_file.h"

namespace lancer {

namespace {

constexpr int kNewtonIterations = 16;  // a cap: 3 or 4 steps are typical
constexpr int kMaxDepth = 10;
constexpr size_t kMaxNodes = size_t(1) << 22;     // 4.2 M spheres, 168 MB: a guard against typos
constexpr double kEpsD = 1.1102230246251565e-16;  // unit roundoff of double
constexpr int kAreaCells = 16;                    // per parameter axis, for area sampling

struct Node {
  Vec3d centre;        // relative to the patch's origin
  double radius = 0;   // rounded up
  int32_t child = -1;  // index of the first of 4 children, or -1 for a leaf
};

struct PatchData {
  bezier::Patch local;  // control points relative to `origin`
  Vec3d origin;         // centre of the whole patch's bounding sphere (world)
  double radius = 0;    // its radius: the patch size every tolerance is relative to
  double maxAbs = 0;    // max |Pij| (local), for the evaluation error bound
  int32_t root = 0;
  int depth = 0;
  unsigned collapsed = 0;  // edges that collapse to a point (bezier::collapsedEdges)
};

// The chord [t0, t1] of the ray o + t d through a sphere. The distance from the centre to
// the line is taken from the perpendicular vector itself, not from |w|^2 - (w.d)^2 / d.d,
// which cancels catastrophically for distant rays and small spheres. (Measured: the exact
// chord prunes enough better than the sqrt-free bound tc -+ r / |d| to be cheaper overall.)
inline bool sphereChord(const Vec3d& o, const Vec3d& d, double invDD, double invLen, const Vec3d& c, double r,
                        double& t0, double& t1) {
  Vec3d w = c - o;
  double tc = dot(w, d) * invDD;
  Vec3d perp = w - d * tc;
  double rr = r + 8 * kEpsD * (std::abs(w.x) + std::abs(w.y) + std::abs(w.z));  // rounding of perp
  double h2 = rr * rr - dot(perp, perp);
  if (h2 < 0) return false;
  double h = std::sqrt(h2) * invLen;
  t0 = tc - h;
  t1 = tc + h;
  return true;
}

class BezierPatches final : public Shape, public UserGeometry {
 public:
  BezierPatches(const std::vector<bezier::Patch>& world, double maxSphereRadius, int maxDepth, bool newton,
                const Transform& toWorld, std::string source)
      : newton_(newton),
        flip_(toWorld.determinant() < 0),
        toObject_(toWorld.inverse()),
        maxDepth_(maxDepth),
        source_(std::move(source)) {
    for (const bezier::Patch& w : world) {
      PatchData pd;
      bezier::boundingSphere(w, pd.origin, pd.radius);
      for (int k = 0; k < 16; ++k) {
        pd.local[k] = w[k] - pd.origin;
        pd.maxAbs = std::max(pd.maxAbs, maxComponent(abs(pd.local[k])));
      }
      pd.collapsed = bezier::collapsedEdges(pd.local, 1e-12 * pd.radius);
      pd.root = int32_t(nodes_.size());
      nodes_.emplace_back();
      build(pd, pd.root, pd.local, 0, maxSphereRadius * pd.radius);
      patches_.push_back(pd);
    }
    buildAreaTable();
  }

  uint32_t attach(EmbreeScene& scene, uint32_t mask) override {
    return scene.addUserGeometry(this, uint32_t(patches_.size()), mask);
  }

  // The box of the control points (convex hull property), rounded outwards to float.
  void bounds(uint32_t primId, Vec3f& lo, Vec3f& hi) const override {
    const PatchData& pd = patches_[primId];
    Vec3d l = pd.local[0], h = pd.local[0];
    for (const Vec3d& p : pd.local) {
      l = min(l, p);
      h = max(h, p);
    }
    l = l + pd.origin;
    h = h + pd.origin;
    for (int i = 0; i < 3; ++i) {
      lo[i] = nextFloatDown(float(l[i]));
      hi[i] = nextFloatUp(float(h[i]));
    }
  }

  bool intersect(uint32_t primId, const Ray& ray, RayHit& hit) const override {
    double t, u, v;
    if (!trace(patches_[primId], ray, hit.t, false, t, u, v)) return false;
    hit.t = float(t);
    hit.u = float(u);
    hit.v = float(v);
    hit.ng = Vec3f(normalAt(patches_[primId], u, v));
    return true;
  }

  // Shadow rays stop at the first accepted root.
  bool occluded(uint32_t primId, const Ray& ray) const override {
    double t, u, v;
    return trace(patches_[primId], ray, ray.tMax, true, t, u, v);
  }

  SurfaceHit surfaceHit(const Ray& ray, const RayHit& hit) const override {
    const PatchData& pd = patches_[hit.primId];
    double u = hit.u, v = hit.v;
    SurfaceHit s;
    Vec3d world;
    if (newton_) {
      // Embree carried (u, v, t) as floats: polish them in double (a float u is good to 6e-8,
      // a few Newton steps restore double accuracy; they only move the point along the patch).
      Vec3d o = Vec3d(ray.origin) - pd.origin, d(ray.direction);
      bezier::NewtonResult r = bezier::newton(pd.local, o, d, u, v, double(hit.t), 0, 1, 0, 1, 4,
                                              8e-15 * pd.radius + 1e-15 * length(o),
                                              1e-6 * pd.radius + 1e-12 * length(o), pd.collapsed);
      if (r.converged && std::abs(r.u - u) < 1e-4 && std::abs(r.v - v) < 1e-4) u = r.u, v = r.v;
      Vec3d local = bezier::point(pd.local, u, v);
      world = pd.origin + local;
      s.p = Vec3f(world);
      double absolute = 1e-11 * pd.radius + 32 * kEpsD * (pd.maxAbs + maxComponent(abs(world)));
      s.pError = abs(s.p) * gamma(1) + Vec3f(float(absolute) * (1 + 2 * kMachineEpsilon));
    } else {
      world = Vec3d(ray.origin) + Vec3d(ray.direction) * double(hit.t);
      s.p = Vec3f(world);
      s.pError = abs(s.p) * gamma(1) + Vec3f(float(leafRadius(pd, u, v)) * (1 + 2 * kMachineEpsilon));
    }
    Vec3d n = normalAt(pd, u, v);
    s.ng = Vec3f(n);
    s.ns = s.ng;
    s.uv = {float(u), float(v)};
    s.objectP = Vec3f(toObject_.point(world));
    s.primId = hit.primId;
    derivatives(pd, u, v, n, s);
    return s;
  }

  float area() const override { return float(totalArea_); }

  // Uniform by area up to the variation of |dP/du x dP/dv| within one of the 16 x 16 cells
  // of each patch (a cell is chosen by its area, then (u, v) uniformly in it).
  SurfaceSample sampleArea(Vec2f u, float uPick) const override {
    double target = double(uPick) * totalArea_;
    size_t cell = std::min<size_t>(
        std::upper_bound(areaCdf_.begin(), areaCdf_.end(), target) - areaCdf_.begin(), areaCdf_.size() - 1);
    size_t perPatch = kAreaCells * kAreaCells;
    const PatchData& pd = patches_[cell / perPatch];
    size_t c = cell % perPatch;
    double pu = (double(c / kAreaCells) + u.x) / kAreaCells, pv = (double(c % kAreaCells) + u.y) / kAreaCells;
    Vec3d world = pd.origin + bezier::point(pd.local, pu, pv);
    SurfaceSample s;
    s.p = Vec3f(world);
    s.pError = abs(s.p) * gamma(1) +
               Vec3f(float(1e-11 * pd.radius + 32 * kEpsD * (pd.maxAbs + maxComponent(abs(world)))));
    s.n = Vec3f(normalAt(pd, pu, pv));
    return s;
  }

  std::string describe() const override {
    int depth = 0;
    for (const PatchData& pd : patches_) depth = std::max(depth, pd.depth);
    return "bezier_patch " + source_ + " (" + std::to_string(patches_.size()) + " patches, " +
           std::to_string(nodes_.size()) + " bounding spheres, depth " + std::to_string(depth) +
           (newton_ ? ", newton" : ", sphere estimate") + ")";
  }

 private:
  // Whitted's descent and the leaf refinement: the nearest accepted root in (ray.tMin, tMax)
  // (any accepted root when anyHit), in double.
  bool trace(const PatchData& pd, const Ray& ray, float tMax, bool anyHit, double& tOut, double& uOut,
             double& vOut) const {
    Vec3d o = Vec3d(ray.origin) - pd.origin, d(ray.direction);
    double invDD = 1 / dot(d, d), invLen = std::sqrt(invDD);
    double tMin = ray.tMin, tBest = tMax;
    double tight = 8e-15 * pd.radius + 1e-15 * length(o), loose = 1e-10 * pd.radius + 1e-13 * length(o);
    struct Entry {
      int32_t node;
      int level;
      double u0, v0, tEnter;
    };
    Entry stack[4 * kMaxDepth + 8];
    int sp = 0;
    double t0, t1;
    const Node& root = nodes_[pd.root];
    if (!sphereChord(o, d, invDD, invLen, root.centre, root.radius, t0, t1) || t1 <= tMin || t0 >= tBest)
      return false;
    stack[sp++] = {pd.root, 0, 0.0, 0.0, t0};
    bool found = false;
    double bu = 0, bv = 0;
    while (sp > 0) {
      Entry e = stack[--sp];
      if (e.tEnter >= tBest) continue;
      const Node& n = nodes_[e.node];
      double h = std::ldexp(1.0, -e.level);
      if (n.child < 0) {
        double uc = e.u0 + 0.5 * h, vc = e.v0 + 0.5 * h, t;
        double tc = dot(n.centre - o, d) * invDD;  // nearest approach to the sphere's centre
        if (newton_) {
          double m = 0.25 * h;
          // Box sides on a collapsed edge of the patch are approached, not clamped onto.
          unsigned soft = pd.collapsed & ((e.u0 == 0 ? 1u : 0u) | (e.u0 + h == 1 ? 2u : 0u) |
                                          (e.v0 == 0 ? 4u : 0u) | (e.v0 + h == 1 ? 8u : 0u));
          bezier::NewtonResult r = bezier::newton(
              pd.local, o, d, uc, vc, tc, std::max(0.0, e.u0 - m), std::min(1.0, e.u0 + h + m),
              std::max(0.0, e.v0 - m), std::min(1.0, e.v0 + h + m), kNewtonIterations, tight, loose, soft);
          if (!r.converged) continue;
          t = r.t, uc = r.u, vc = r.v;
        } else {
          t = tc;
        }
        // Embree keeps t as a float: the root must stay in range after rounding too.
        if (t > tMin && t<tBest&& float(t)> ray.tMin && float(t) < tMax) {
          tBest = t, bu = uc, bv = vc;
          found = true;
          if (anyHit) break;
        }
        continue;
      }
      // Children whose spheres the ray crosses within (tMin, tBest), pushed far to near.
      Entry kids[4];
      int count = 0;
      for (int k = 0; k < 4; ++k) {
        const Node& c = nodes_[n.child + k];
        if (!sphereChord(o, d, invDD, invLen, c.centre, c.radius, t0, t1) || t1 <= tMin || t0 >= tBest)
          continue;
        Entry ke{n.child + k, e.level + 1, e.u0 + (k >> 1) * 0.5 * h, e.v0 + (k & 1) * 0.5 * h, t0};
        int j = count++;
        while (j > 0 && kids[j - 1].tEnter < ke.tEnter) kids[j] = kids[j - 1], --j;
        kids[j] = ke;
      }
      for (int k = 0; k < count; ++k) stack[sp++] = kids[k];
    }
    tOut = tBest, uOut = bu, vOut = bv;
    return found;
  }

  // Fills nodes_[slot] for patch p at `level`, and its children while the sphere is too big.
  void build(PatchData& pd, int32_t slot, const bezier::Patch& p, int level, double threshold) {
    Node n;
    bezier::boundingSphere(p, n.centre, n.radius);
    // de Casteljau in double moves the control points by a few ulps: widen accordingly.
    n.radius = n.radius * (1 + 1e-12) + 1e-13 * pd.radius;
    pd.depth = std::max(pd.depth, level);
    if (level < maxDepth_ && n.radius > threshold) {
      if (nodes_.size() + 4 > kMaxNodes)
        throw Error("the bounding-sphere tree would exceed " + std::to_string(kMaxNodes) +
                    " spheres: raise max_sphere_radius or lower max_depth");
      bezier::Patch kids[4];
      bezier::split4(p, kids);
      n.child = int32_t(nodes_.size());
      nodes_.resize(nodes_.size() + 4);
      nodes_[slot] = n;
      for (int k = 0; k < 4; ++k) build(pd, n.child + k, kids[k], level + 1, threshold);
    } else {
      nodes_[slot] = n;
    }
  }

  // dpdu, dpdv: the exact partial derivatives P_u, P_v of the bicubic at (u, v) (the patches
  // are stored in world space, so no transform). dndu, dndv by the Weingarten equations,
  // with E, F, G the first and e, f, g the second fundamental form (e = n . P_uu, ...):
  //   dn/du = ((f F - e G) P_u + (e F - f E) P_v) / (E G - F^2),
  //   dn/dv = ((g F - f G) P_u + (f F - g E) P_v) / (E G - F^2),
  // n being the hit's unit normal (flipped under a mirroring transform, which flips e, f, g
  // and so dn alike). Where the patch is singular (a collapsed edge: the teapot's knob and
  // bottom, P_u or P_v zero and normal() falls back to a limit normal) the tangents are an
  // orthonormal frame of n scaled by the patch's bounding radius, and dndu = dndv = 0.
  void derivatives(const PatchData& pd, double u, double v, const Vec3d& n, SurfaceHit& s) const {
    bezier::Eval2 e = bezier::evaluate2(pd.local, u, v);
    double E = dot(e.du, e.du), F = dot(e.du, e.dv), G = dot(e.dv, e.dv), det = E * G - F * F;
    // Regular: both tangents non-negligible and not parallel (the test of bezier::normal).
    bool regular = std::sqrt(E) > 1e-7 * pd.radius && std::sqrt(G) > 1e-7 * pd.radius &&
                   det > 1e-14 * E * G && std::isfinite(det);
    if (!regular) {
      Vec3d a, b;
      tangentFrame(n, pd.radius, a, b);
      s.dpdu = Vec3f(a);
      s.dpdv = Vec3f(b);
      return;
    }
    s.dpdu = Vec3f(e.du);
    s.dpdv = Vec3f(e.dv);
    double L = dot(n, e.duu), M = dot(n, e.duv), N = dot(n, e.dvv);
    s.dndu = Vec3f((e.du * (M * F - L * G) + e.dv * (L * F - M * E)) / det);
    s.dndv = Vec3f((e.du * (N * F - M * G) + e.dv * (M * F - N * E)) / det);
  }

  Vec3d normalAt(const PatchData& pd, double u, double v) const {
    Vec3d n = bezier::normal(pd.local, u, v, pd.radius);
    return flip_ ? -n : n;
  }

  // The radius of the leaf whose parameter square holds (u, v).
  double leafRadius(const PatchData& pd, double u, double v) const {
    int32_t node = pd.root;
    double u0 = 0, v0 = 0, h = 1;
    while (nodes_[node].child >= 0) {
      h *= 0.5;
      int a = u >= u0 + h, b = v >= v0 + h;
      u0 += a * h, v0 += b * h;
      node = nodes_[node].child + 2 * a + b;
    }
    return nodes_[node].radius;
  }

  void buildAreaTable() {
    double sum = 0;
    for (const PatchData& pd : patches_)
      for (int i = 0; i < kAreaCells; ++i)
        for (int j = 0; j < kAreaCells; ++j) {
          bezier::Eval e = bezier::evaluate(pd.local, (i + 0.5) / kAreaCells, (j + 0.5) / kAreaCells);
          sum += length(cross(e.du, e.dv)) / (kAreaCells * kAreaCells);
          areaCdf_.push_back(sum);
        }
    totalArea_ = sum;
  }

  std::vector<PatchData> patches_;
  std::vector<Node> nodes_;
  std::vector<double> areaCdf_;
  double totalArea_ = 0;
  bool newton_ = true, flip_ = false;
  Transform toObject_;
  int maxDepth_ = 8;
  std::string source_;
};

std::vector<bezier::Patch> readInlinePatches(const Params& params) {
  const Json& list = params.raw("patches");
  if (!list.is_array() || list.empty())
    params.fail("patches", "expected a non-empty list of patches (each 16 control points [x, y, z]), got " +
                               describeJson(list));
  std::vector<bezier::Patch> out(list.size());
  for (size_t p = 0; p < list.size(); ++p) {
    std::string key = "patches[" + std::to_string(p) + "]";
    const Json& patch = list[p];
    if (!patch.is_array() || patch.size() != 16)
      params.fail(key, "expected a list of 16 control points [x, y, z], got " + describeJson(patch));
    for (size_t k = 0; k < 16; ++k) {
      const Json& point = patch[k];
      bool ok = point.is_array() && point.size() == 3;
      for (size_t c = 0; ok && c < 3; ++c) ok = point[c].is_number() && std::isfinite(point[c].get<double>());
      if (!ok)
        params.fail(key + "[" + std::to_string(k) + "]",
                    "expected a point [x, y, z] of finite numbers, got " + describeJson(point));
      out[p][k] = {point[0].get<double>(), point[1].get<double>(), point[2].get<double>()};
    }
  }
  return out;
}

std::unique_ptr<Shape> makeBezierPatch(const Params& params, BuildContext& context) {
  std::vector<bezier::Patch> patches;
  std::string source;
  if (params.has("file")) {
    if (params.has("patches")) params.fail("patches", "give either 'file' or inline 'patches', not both");
    patches = *context.readAsset<std::vector<bezier::Patch>>(
        params, "file", "patches", "",
        [&](const auto& path) { return readPatchFile(path.string(), params.string("file")); },
        [](const std::vector<bezier::Patch>& v) { return vectorBytes(v); });
    source = "'" + params.string("file") + "'";
  } else if (params.has("patches")) {
    patches = readInlinePatches(params);
    source = "inline";
  } else {
    params.fail("", "give the control points as 'patches' or a patch 'file'");
  }
  double maxSphereRadius = params.positive("max_sphere_radius", 0.05);
  int maxDepth = params.integer("max_depth", 8, 0);
  if (maxDepth > kMaxDepth)
    params.fail("max_depth", "expected at most " + std::to_string(kMaxDepth) +
                                 " (4^depth spheres per patch), got " + std::to_string(maxDepth));
  bool newton = params.boolean("newton", true);
  Transform toWorld = readTransform(params, "transform");
  for (size_t p = 0; p < patches.size(); ++p) {
    for (Vec3d& c : patches[p]) c = toWorld.point(c);
    Vec3d centre;
    double radius;
    bezier::boundingSphere(patches[p], centre, radius);
    if (!(radius > 0))
      throw Error(params.file() + ": " + params.pathOf(params.has("file") ? "file" : "patches") + ": patch " +
                  std::to_string(p + 1) + " is degenerate (all 16 control points coincide)");
  }
  try {
    return std::make_unique<BezierPatches>(patches, maxSphereRadius, maxDepth, newton, toWorld, source);
  } catch (const Error& e) {
    params.fail("max_sphere_radius", e.what());
  }
}

}  // namespace

LANCER_REGISTER_TYPE(Shape, "bezier_patch", makeBezierPatch);

}  // namespace lancer
