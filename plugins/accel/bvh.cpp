// "bvh": a bounding volume hierarchy built with the binned surface area heuristic.
//
//   "accelerator": {"type": "bvh", "bounding_volume": "aabb", "width": 4, "leaf_size": 16, "bins": 16}
//
// bounding_volume  "aabb" (default): axis-aligned boxes; "slabs": Kajiya's bounding
//                  volumes (section 3.4.4.2 of the seed), the intersection of seven slabs:
//                  the three axis normals and the four diagonal normals <1,1,1>, <-1,1,1>,
//                  <-1,-1,1>, <1,-1,1>. Each child's pair {D1, D2} per normal is the min
//                  and max of the projections of its vertices; a ray meets a child when
//                  the intersection of its seven ray-slab intervals is not empty.
// width            2 or 4 children per node (default 4): the children's volumes of one
//                  node are stored side by side and tested together (SSE for width 4).
// leaf_size        the most primitives in a leaf, 1 to 16 (default 16); below it the SAH
//                  decides whether a leaf is cheaper than a split.
// bins             SAH bins per axis, 4 to 64 (default 16).
// traversal_cost   the SAH's cost of visiting a node, relative to testing one pack of four
//                  triangles or one user primitive (default 2). The defaults were measured
//                  (docs/accelerators.md): leaves of up to 16 with traversal cost 2 trace
//                  10-30% faster than leaves of up to 4 with cost 1, and build 2x faster.
//
// The build splits along the centroid bounds, binned, choosing the split of least
// SAH cost; a node of width 4 is made by splitting its largest child until it has four.
// Subtrees above a few thousand primitives are built in parallel (TBB). A leaf holds one
// kind of primitive: triangles are stored in packs of four, side by side, and tested
// four at a time (SSE) by the same watertight test, operation for operation, as the
// scalar one of common.h (so the octree and grid, which use that one, find the same
// bits); the SAH counts a leaf's cost in packs. Each child also carries the OR of the
// object masks below it, so a subtree no ray of that kind can see is skipped.
//
// Slab intervals are conservative in float: axis slabs as in common.h; for a diagonal
// normal n the ray's n.o and n.d are computed in double, and t = (D - n.o) / (n.d) in
// float is widened by the error of rounding n.o (|n.o| / |n.d| ulps) and by 2 gamma(3)
// relative; the D values are rounded outwards when they are computed (in double).
#include <emmintrin.h>
#include <tbb/task_group.h>

#include <cstdio>
#include <memory>

#include "core/error.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/scene/scene.h"
#include "plugins/accel/common.h"

namespace lancer::accel {

namespace {

// A child reference: an inner node's index, or a leaf: bit 31, bit 30 for user geometry,
// the first pack of four triangles (or the first user primitive) in bits 4-29 and the
// count less one in bits 0-3.
constexpr uint32_t kLeafBit = 0x80000000u, kUserBit = 0x40000000u;
constexpr int kMaxLeaf = 16;
inline bool isLeaf(uint32_t ref) {
  return ref & kLeafBit;
}
inline uint32_t leafFirst(uint32_t ref) {
  return (ref & 0x3fffffffu) >> 4;
}
inline uint32_t leafCount(uint32_t ref) {
  return (ref & 15u) + 1;
}
inline uint32_t makeLeaf(uint32_t first, uint32_t count, bool user = false) {
  return kLeafBit | (user ? kUserBit : 0u) | (first << 4) | (count - 1);
}

// The seed's normals beyond the axes (unnormalised: t = (D - n.o) / n.d does not care).
constexpr double kDiagonals[4][3] = {{1, 1, 1}, {-1, 1, 1}, {-1, -1, 1}, {1, -1, 1}};

inline float roundDown(double x) {
  float f = float(x);
  return double(f) > x ? nextFloatDown(f) : f;
}
std::string formatCost(float c) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", double(c));
  return buf;
}

inline float roundUp(double x) {
  float f = float(x);
  return double(f) < x ? nextFloatUp(f) : f;
}

// K slabs: 3 (a box) or 7 (Kajiya's). slab[2k] is D1 (lower) of normal k, slab[2k+1] D2.
template <int K>
struct Volume {
  float d[2 * K];
  void clear() {
    for (int k = 0; k < K; ++k) d[2 * k] = kInf, d[2 * k + 1] = -kInf;
  }
  void extend(const Volume& o) {
    for (int k = 0; k < K; ++k)
      d[2 * k] = std::min(d[2 * k], o.d[2 * k]), d[2 * k + 1] = std::max(d[2 * k + 1], o.d[2 * k + 1]);
  }
};

template <int N, int K>
struct alignas(64) Node {
  float slab[2 * K][N];
  uint32_t child[N];
  uint8_t mask[N];  // OR of the object masks below each child
};

// Per ray: for each normal n, 1 / n.d, which of D1, D2 is met first, and the ray's n.o
// moved outward for each of the two, so that t = (D - n.o) / (n.d) is conservative for the
// triangles the leaves' test can report, not only for the exact triangles.
//
// That test (common.h) computes the vertices' sheared coordinates relative to the ray,
// x = (a_kx - o_kx) - S_x (a_kz - o_kz), in float: with |S_x| <= 1, each is off by at most
// gamma(2) |X| + gamma(4) |Z| <= 2 gamma(4) M, where M bounds |p - o| (max norm) over the
// box of the scene's triangles (user geometry has its own tests). The float edge functions U, V, W then move
// an edge by at most about 2 gamma(2) of the 2D coordinates near the ray (<= 2 M). So it answers for a
// triangle whose vertices moved by up to delta = 4 gamma(4) M in the kx and ky axes, and it may report a hit
// just outside the exact triangle, and outside the exact bounding volume of its node: a ray aimed at a vertex
// where two nodes meet found no triangle in either (a miss seen in Accel.WatertightAtEdgesAndVertices). Every
// slab plane is therefore moved outward by |n|_1 delta, folded into the origin: n.o moved
// by that and by enough to cover its own rounding to float, so the node test costs what
// it did. The relative error of the t themselves is kGrow's.
template <int K>
struct RaySlabs {
  float oNear[K], oFar[K], inv[K];
  int nearIdx[K], farIdx[K];
  RaySlabs(const RayData& r, const Box& scene) {
    // M in float: each |corner - o| rounds by half an ulp at most, which 1 + 2^-20 covers.
    float m = 0;
    if (!scene.empty())
      for (int a = 0; a < 3; ++a)
        m = std::max(m, std::max(std::abs(scene.lo[a] - r.o[a]), std::abs(scene.hi[a] - r.o[a])));
    const float delta = 4 * gamma(4) * (1 + 0x1p-20f) * m;
    for (int k = 0; k < K; ++k) {
      bool negative;
      float up, down;
      // inv > 0: the entry (D1 - o) inv is smaller, the exit (D2 - o) inv larger, for a
      // larger origin at D1 and a smaller one at D2; inv < 0 the other way round. The
      // shifted origin rounds once, by half an ulp of the sum at most: the shift is
      // enlarged by 2^-22 of the origin and of itself, so the rounded value lies beyond
      // the exact one, without a rounding mode or a branch.
      if (k < 3) {
        inv[k] = r.inv[k];  // +-inf for a zero component
        negative = r.sign[k];
        const float shift = (delta + std::abs(r.o[k]) * 0x1p-22f) * (1 + 0x1p-22f);
        up = r.o[k] + shift;
        down = r.o[k] - shift;
      } else {
        const double* n = kDiagonals[k - 3];
        double no = n[0] * r.o.x + n[1] * r.o.y + n[2] * r.o.z;  // a sum of three floats: ~exact
        double nd = n[0] * r.d.x + n[1] * r.d.y + n[2] * r.d.z;
        inv[k] = float(1.0 / nd);  // +inf for nd == 0
        negative = std::signbit(inv[k]);
        // Rounding n.o to float is the shifted origin's one rounding.
        const double shift = (3 * double(delta) + std::abs(no) * 0x1p-22) * (1 + 0x1p-22);
        up = float(no + shift);
        down = float(no - shift);
      }
      oNear[k] = negative ? down : up;
      oFar[k] = negative ? up : down;
      nearIdx[k] = 2 * k + (negative ? 1 : 0);
      farIdx[k] = 2 * k + (negative ? 0 : 1);
    }
  }
};

constexpr float kGrow = 1 + 4 * gamma(3);  // 2 gamma(3) for the axes, more for the diagonals

template <int N, int K>
inline int testNode(const Node<N, K>& n, const RaySlabs<K>& rs, float tMin, float tMax, float* tNear) {
  if constexpr (N == 4) {
    __m128 a = _mm_set1_ps(tMin), b = _mm_set1_ps(tMax);
    for (int k = 0; k < K; ++k) {
      __m128 inv = _mm_set1_ps(rs.inv[k]);
      __m128 t0 = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(n.slab[rs.nearIdx[k]]), _mm_set1_ps(rs.oNear[k])), inv);
      __m128 t1 = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(n.slab[rs.farIdx[k]]), _mm_set1_ps(rs.oFar[k])), inv);
      a = _mm_max_ps(t0, a);  // a NaN slab (ray in its plane) leaves a unchanged
      b = _mm_min_ps(t1, b);
    }
    b = _mm_mul_ps(b, _mm_set1_ps(kGrow));
    _mm_storeu_ps(tNear, a);
    return _mm_movemask_ps(_mm_cmple_ps(a, b));
  } else {
    int m = 0;
    for (int i = 0; i < N; ++i) {
      float a = tMin, b = tMax;
      for (int k = 0; k < K; ++k) {
        float t0 = (n.slab[rs.nearIdx[k]][i] - rs.oNear[k]) * rs.inv[k];
        float t1 = (n.slab[rs.farIdx[k]][i] - rs.oFar[k]) * rs.inv[k];
        a = maxKeep(a, t0);
        b = minKeep(b, t1);
      }
      b *= kGrow;
      tNear[i] = a;
      if (a <= b) m |= 1 << i;
    }
    return m;
  }
}

// ---- leaves: four triangles side by side ------------------------------------------------

// 160 bytes; the (geomId, primId) of lane l of pack k are keys_[4 k + l], read only for
// the hit found and for ties, so that a pack test reads two and a half cache lines.
struct alignas(16) Tri4 {
  float v[3][3][4];  // vertex, axis, lane
  uint32_t mask[4];  // 0 in unused lanes: never hit
  Vec3f vertex(int lane, int k) const { return {v[k][0][lane], v[k][1][lane], v[k][2][lane]}; }
};

// The ray, broadcast for the 4-wide triangle test.
struct RayTri4 {
  __m128 o[3], Sx, Sy, Sz, tMin;
  __m128i mask;
  int kx, ky, kz;
  explicit RayTri4(const RayData& r) {
    for (int a = 0; a < 3; ++a) o[a] = _mm_set1_ps(r.o[a]);
    Sx = _mm_set1_ps(r.Sx);
    Sy = _mm_set1_ps(r.Sy);
    Sz = _mm_set1_ps(r.Sz);
    tMin = _mm_set1_ps(r.tMin);
    mask = _mm_set1_epi32(int(r.mask));
    kx = r.kx, ky = r.ky, kz = r.kz;
  }
};

inline __m128 absPs(__m128 x) {
  return _mm_andnot_ps(_mm_set1_ps(-0.0f), x);
}
inline __m128 max3(__m128 a, __m128 b, __m128 c) {
  return _mm_max_ps(a, _mm_max_ps(b, c));
}

// intersectTriangle (common.h) on four triangles at once, operation for operation: the
// lanes hit with tMin < t < tMax, and their t, u, v.
LANCER_ACCEL_INLINE int intersectTriangles4(const RayTri4& r, const Tri4& p, __m128 tMax, float* tOut,
                                            float* uOut, float* vOut) {
  const __m128 Akx = _mm_sub_ps(_mm_load_ps(p.v[0][r.kx]), r.o[r.kx]),
               Aky = _mm_sub_ps(_mm_load_ps(p.v[0][r.ky]), r.o[r.ky]),
               Akz = _mm_sub_ps(_mm_load_ps(p.v[0][r.kz]), r.o[r.kz]);
  const __m128 Bkx = _mm_sub_ps(_mm_load_ps(p.v[1][r.kx]), r.o[r.kx]),
               Bky = _mm_sub_ps(_mm_load_ps(p.v[1][r.ky]), r.o[r.ky]),
               Bkz = _mm_sub_ps(_mm_load_ps(p.v[1][r.kz]), r.o[r.kz]);
  const __m128 Ckx = _mm_sub_ps(_mm_load_ps(p.v[2][r.kx]), r.o[r.kx]),
               Cky = _mm_sub_ps(_mm_load_ps(p.v[2][r.ky]), r.o[r.ky]),
               Ckz = _mm_sub_ps(_mm_load_ps(p.v[2][r.kz]), r.o[r.kz]);
  const __m128 Ax = _mm_sub_ps(Akx, _mm_mul_ps(r.Sx, Akz)), Ay = _mm_sub_ps(Aky, _mm_mul_ps(r.Sy, Akz));
  const __m128 Bx = _mm_sub_ps(Bkx, _mm_mul_ps(r.Sx, Bkz)), By = _mm_sub_ps(Bky, _mm_mul_ps(r.Sy, Bkz));
  const __m128 Cx = _mm_sub_ps(Ckx, _mm_mul_ps(r.Sx, Ckz)), Cy = _mm_sub_ps(Cky, _mm_mul_ps(r.Sy, Ckz));
  __m128 U = _mm_sub_ps(_mm_mul_ps(Cx, By), _mm_mul_ps(Cy, Bx));
  __m128 V = _mm_sub_ps(_mm_mul_ps(Ax, Cy), _mm_mul_ps(Ay, Cx));
  __m128 W = _mm_sub_ps(_mm_mul_ps(Bx, Ay), _mm_mul_ps(By, Ax));
  const __m128 zero = _mm_setzero_ps();
  int zeros = _mm_movemask_ps(
      _mm_or_ps(_mm_or_ps(_mm_cmpeq_ps(U, zero), _mm_cmpeq_ps(V, zero)), _mm_cmpeq_ps(W, zero)));
  if (zeros) {  // the double recomputation of the scalar test, lane by lane
    alignas(16) float u[4], v[4], w[4], ax[4], ay[4], bx[4], by[4], cx[4], cy[4];
    _mm_store_ps(u, U), _mm_store_ps(v, V), _mm_store_ps(w, W);
    _mm_store_ps(ax, Ax), _mm_store_ps(ay, Ay), _mm_store_ps(bx, Bx), _mm_store_ps(by, By),
        _mm_store_ps(cx, Cx), _mm_store_ps(cy, Cy);
    for (int i = 0; i < 4; ++i)
      if (zeros & (1 << i)) {
        u[i] = float(double(cx[i]) * double(by[i]) - double(cy[i]) * double(bx[i]));
        v[i] = float(double(ax[i]) * double(cy[i]) - double(ay[i]) * double(cx[i]));
        w[i] = float(double(bx[i]) * double(ay[i]) - double(by[i]) * double(ax[i]));
      }
    U = _mm_load_ps(u), V = _mm_load_ps(v), W = _mm_load_ps(w);
  }
  const __m128 negative =
      _mm_or_ps(_mm_or_ps(_mm_cmplt_ps(U, zero), _mm_cmplt_ps(V, zero)), _mm_cmplt_ps(W, zero));
  const __m128 positive =
      _mm_or_ps(_mm_or_ps(_mm_cmpgt_ps(U, zero), _mm_cmpgt_ps(V, zero)), _mm_cmpgt_ps(W, zero));
  const __m128 det = _mm_add_ps(_mm_add_ps(U, V), W);
  const __m128i laneMask = _mm_and_si128(_mm_load_si128(reinterpret_cast<const __m128i*>(p.mask)), r.mask);
  __m128 ok = _mm_andnot_ps(_mm_and_ps(negative, positive), _mm_cmpneq_ps(det, zero));
  ok = _mm_andnot_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(laneMask, _mm_setzero_si128())), ok);
  if (!_mm_movemask_ps(ok)) return 0;
  const __m128 Az = _mm_mul_ps(r.Sz, Akz), Bz = _mm_mul_ps(r.Sz, Bkz), Cz = _mm_mul_ps(r.Sz, Ckz);
  const __m128 T = _mm_add_ps(_mm_add_ps(_mm_mul_ps(U, Az), _mm_mul_ps(V, Bz)), _mm_mul_ps(W, Cz));
  const __m128 rcp = _mm_div_ps(_mm_set1_ps(1.0f), det);
  const __m128 t = _mm_mul_ps(T, rcp);
  ok = _mm_and_ps(ok, _mm_and_ps(_mm_cmpgt_ps(t, r.tMin), _mm_cmplt_ps(t, tMax)));
  if (!_mm_movemask_ps(ok)) return 0;
  // The bound on the error of t near 0 (common.h).
  const __m128 maxZ = max3(absPs(Az), absPs(Bz), absPs(Cz));
  const __m128 maxX = max3(absPs(Ax), absPs(Bx), absPs(Cx));
  const __m128 maxY = max3(absPs(Ay), absPs(By), absPs(Cy));
  const __m128 g2 = _mm_set1_ps(gamma(2)), g3 = _mm_set1_ps(gamma(3)), g5 = _mm_set1_ps(gamma(5));
  const __m128 dZ = _mm_mul_ps(g3, maxZ), dX = _mm_mul_ps(g5, _mm_add_ps(maxX, maxZ)),
               dY = _mm_mul_ps(g5, _mm_add_ps(maxY, maxZ));
  const __m128 dE = _mm_mul_ps(
      _mm_set1_ps(2.0f), _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_mul_ps(g2, maxX), maxY), _mm_mul_ps(dY, maxX)),
                                    _mm_mul_ps(dX, maxY)));
  const __m128 maxE = max3(absPs(U), absPs(V), absPs(W));
  const __m128 dT = _mm_mul_ps(
      _mm_mul_ps(_mm_set1_ps(3.0f),
                 _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_mul_ps(g3, maxE), maxZ), _mm_mul_ps(dE, maxZ)),
                            _mm_mul_ps(dZ, maxE))),
      absPs(rcp));
  const __m128 minZ = _mm_min_ps(Az, _mm_min_ps(Bz, Cz));
  ok = _mm_and_ps(ok, _mm_or_ps(_mm_cmpgt_ps(t, dT), _mm_cmpgt_ps(minZ, dZ)));
  int m = _mm_movemask_ps(ok);
  if (m) {
    _mm_storeu_ps(tOut, t);
    _mm_storeu_ps(uOut, _mm_mul_ps(V, rcp));
    _mm_storeu_ps(vOut, _mm_mul_ps(W, rcp));
  }
  return m;
}

// ---- build ---------------------------------------------------------------------------

struct Ref {
  Vec3f lo;
  uint32_t id;
  Vec3f hi;
  uint32_t user;                              // 1 for user geometry
  Vec3f centroid() const { return lo + hi; }  // twice the centre: binning only needs order
};

struct Range {
  uint32_t begin = 0, end = 0, users = 0;
  Box bounds, centroids;
  uint32_t count() const { return end - begin; }
};

constexpr int kSplitHalves = -1;  // all centroids equal: split the index range in half
constexpr int kSplitKinds = -2;   // triangles and user geometry into different leaves

struct Split {
  int axis = kSplitHalves;
  int bin = 0;
  float cost = kInf;
};

struct BuildSettings {
  int width = 4, leafSize = 16, bins = 16;
  float traversalCost = 2, intersectionCost = 1;
};

// Leaf cost in tests: triangles four at a time, user primitives one at a time.
inline float leafTests(uint32_t n, uint32_t users) {
  return float((n - users + 3) / 4 + users);
}

class Builder {
 public:
  Builder(std::vector<Ref>& refs, const BuildSettings& s) : refs_(refs), s_(s) {}

  // SAH: the best binned split of r, and whether a leaf is cheaper.
  bool chooseSplit(const Range& r, int depth, Split& out) const {
    uint32_t n = r.count();
    if (n <= 1) return false;
    float leafCost = s_.intersectionCost * leafTests(n, r.users);
    const int B = s_.bins;
    Vec3f ext = r.centroids.extent();
    bool forceMedian = depth > 48;  // guards the depth against pathological distributions
    Split best;
    best.axis = kSplitHalves;
    if (!forceMedian && maxComponent(ext) > 0) {
      struct Bin {
        Box b;
        uint32_t n = 0, users = 0;
      };
      Bin bins[3][64];
      Vec3f scale;
      for (int a = 0; a < 3; ++a) {
        scale[a] = ext[a] > 0 ? float(B) * (1 - 1e-6f) / ext[a] : 0;
        if (!std::isfinite(scale[a])) scale[a] = 0, ext[a] = 0;  // a denormal extent: do not bin
      }
      const Vec3f base = r.centroids.lo;
      for (uint32_t i = r.begin; i < r.end; ++i) {
        const Ref& ref = refs_[i];
        Vec3f c = ref.centroid();
        for (int a = 0; a < 3; ++a) {
          int k = std::min(B - 1, int((c[a] - base[a]) * scale[a]));
          Bin& bin = bins[a][k];
          bin.b.lo = min(bin.b.lo, ref.lo);
          bin.b.hi = max(bin.b.hi, ref.hi);
          ++bin.n;
          bin.users += ref.user;
        }
      }
      for (int a = 0; a < 3; ++a) {
        if (!(ext[a] > 0)) continue;
        float rightCost[64];
        uint32_t rightCount[64];
        Box acc;
        uint32_t cnt = 0, users = 0;
        for (int k = B - 1; k > 0; --k) {
          acc.extend(bins[a][k].b);
          cnt += bins[a][k].n;
          users += bins[a][k].users;
          rightCost[k] = cnt ? acc.halfArea() * leafTests(cnt, users) : 0;
          rightCount[k] = cnt;
        }
        acc = Box();
        cnt = 0;
        users = 0;
        for (int k = 0; k < B - 1; ++k) {
          acc.extend(bins[a][k].b);
          cnt += bins[a][k].n;
          users += bins[a][k].users;
          if (cnt == 0 || rightCount[k + 1] == 0) continue;
          float cost = acc.halfArea() * leafTests(cnt, users) + rightCost[k + 1];
          if (cost < best.cost) best = {a, k + 1, cost};
        }
      }
    }
    float area = r.bounds.halfArea();
    if (best.axis >= 0)
      best.cost =
          s_.traversalCost + s_.intersectionCost * (area > 0 ? best.cost / area : leafTests(n, r.users));
    if (n <= uint32_t(s_.leafSize) && !(best.cost < leafCost)) {
      if (r.users == 0 || r.users == n) return false;  // a leaf
      best.axis = kSplitKinds;                         // a leaf holds one kind only
    }
    out = best;
    return true;
  }

  void partition(const Range& r, const Split& s, Range& left, Range& right) {
    uint32_t mid;
    if (s.axis == kSplitHalves) {
      mid = r.begin + r.count() / 2;
    } else if (s.axis == kSplitKinds) {
      auto it = std::partition(refs_.begin() + r.begin, refs_.begin() + r.end,
                               [](const Ref& ref) { return !ref.user; });
      mid = uint32_t(it - refs_.begin());
    } else {
      const int a = s.axis;
      const float base = r.centroids.lo[a];
      const float ext = r.centroids.extent()[a];
      const float scale = float(s_.bins) * (1 - 1e-6f) / ext;
      const int B = s_.bins;
      auto it = std::partition(refs_.begin() + r.begin, refs_.begin() + r.end, [&](const Ref& ref) {
        return std::min(B - 1, int((ref.centroid()[a] - base) * scale)) < s.bin;
      });
      mid = uint32_t(it - refs_.begin());
    }
    if (mid == r.begin || mid == r.end) mid = r.begin + r.count() / 2;  // cannot happen; be safe
    left = measure(r.begin, mid);
    right = measure(mid, r.end);
  }

  Range measure(uint32_t begin, uint32_t end) const {
    Range r;
    r.begin = begin;
    r.end = end;
    for (uint32_t i = begin; i < end; ++i) {
      r.bounds.lo = min(r.bounds.lo, refs_[i].lo);
      r.bounds.hi = max(r.bounds.hi, refs_[i].hi);
      r.centroids.extend(refs_[i].centroid());
      r.users += refs_[i].user;
    }
    return r;
  }

 private:
  std::vector<Ref>& refs_;
  const BuildSettings& s_;
};

// ---- the accelerator -----------------------------------------------------------------

constexpr uint32_t kUserHit = 0x80000000u;  // HitRecord::prim of a user primitive

template <int N, int K>
class Bvh final : public Accelerator {
 public:
  using NodeT = Node<N, K>;
  explicit Bvh(const BuildSettings& s) : s_(s) {}

  void build(const Scene& scene) override {
    geometry_ = SceneGeometry::gather(scene, "bvh");
    const size_t n = geometry_.prims.size();
    if (n >= (1u << 26)) throw Error("bvh: more than 2^26 primitives");
    std::vector<Ref> refs(n);
    for (size_t i = 0; i < n; ++i)
      refs[i] = {geometry_.bounds[i].lo, uint32_t(i), geometry_.bounds[i].hi, geometry_.prims[i].user};
    sceneBox_ = Box();
    for (size_t i = 0; i < n; ++i)
      if (!geometry_.prims[i].user) sceneBox_.extend(geometry_.bounds[i]);
    if constexpr (K == 7) {
      primSlabs_.resize(n);
      for (size_t i = 0; i < n; ++i) primSlabs_[i] = primitiveVolume(uint32_t(i));
    }
    nodes_.reset(n ? new NodeT[n + 1] : nullptr);
    nodeCount_ = 0;
    depth_ = 0;
    root_ = ~0u;
    packs_.clear();
    keys_.clear();
    users_.clear();
    if (n) {
      Builder builder(refs, s_);
      currentRefs_ = &refs;
      Range all = builder.measure(0, uint32_t(n));
      root_ = buildRef(builder, all, 0);
      currentRefs_ = nullptr;
      // Leaves: ranges of refs become packs of four triangles or runs of user primitives.
      uint32_t* rootSlot = &root_;
      auto convert = [&](uint32_t ref) {
        uint32_t first = leafFirst(ref), count = leafCount(ref);
        if (refs[first].user) {
          uint32_t at = uint32_t(users_.size());
          for (uint32_t i = first; i < first + count; ++i) users_.push_back(geometry_.prims[refs[i].id]);
          return makeLeaf(at, count, true);
        }
        uint32_t at = uint32_t(packs_.size()), packs = (count + 3) / 4;
        keys_.resize(4 * (packs_.size() + packs), ~0ull);
        for (uint32_t k = 0; k < packs; ++k) {
          Tri4 t{};
          for (uint32_t lane = 0; lane < 4; ++lane) {
            uint32_t i = first + 4 * k + lane;
            if (i >= first + count) break;
            const Primitive& p = geometry_.prims[refs[i].id];
            const Vec3f* v[3] = {&p.p0, &p.p1, &p.p2};
            for (int j = 0; j < 3; ++j)
              for (int a = 0; a < 3; ++a) t.v[j][a][lane] = (*v[j])[a];
            t.mask[lane] = p.mask;
            keys_[4 * packs_.size() + lane] = p.key();
          }
          packs_.push_back(t);
        }
        return makeLeaf(at, packs);
      };
      if (isLeaf(root_)) {
        *rootSlot = convert(root_);
      } else {
        // Depth first, children in slot order: nodes and their leaves' packs are laid out
        // in the order a ray visits them (the parallel build allocated nodes in any order).
        std::unique_ptr<NodeT[]> ordered(new NodeT[nodeCount_.load()]);
        uint32_t next = 0;
        struct Item {
          uint32_t oldIndex;
          uint32_t* slot;
        };
        std::vector<Item> todo{{root_, &root_}};
        while (!todo.empty()) {
          Item it = todo.back();
          todo.pop_back();
          uint32_t index = next++;
          ordered[index] = nodes_[it.oldIndex];
          *it.slot = index;
          NodeT& node = ordered[index];
          for (int i = 0; i < N; ++i)
            if (node.mask[i] && isLeaf(node.child[i])) node.child[i] = convert(node.child[i]);
          for (int i = N - 1; i >= 0; --i)
            if (node.mask[i] && !isLeaf(node.child[i])) todo.push_back({node.child[i], &node.child[i]});
        }
        nodes_ = std::move(ordered);
      }
      if (packs_.size() >= (1u << 26)) throw Error("bvh: more than 2^26 triangle packs");
    }
    triangles_ = geometry_.triangles;
    userByGeom_ = std::move(geometry_.userByGeom);
    geometry_ = SceneGeometry();
    primSlabs_ = {};
    if (n && isLeaf(root_)) nodes_.reset();
    packs_.shrink_to_fit();
    keys_.shrink_to_fit();
    users_.shrink_to_fit();
  }

  bool intersect(const Ray& ray, RayHit& hit) const override {
    if (root_ == ~0u) return false;
    RayData r(ray);
    RaySlabs<K> rs(r, sceneBox_);
    RayTri4 r4(r);
    HitRecord best;
    best.t = ray.tMax;
    struct Entry {
      uint32_t ref;
      float tNear;
    } stack[kStack];
    int sp = 0;
    stack[sp++] = {root_, r.tMin};
    alignas(16) float tNear[N > 4 ? N : 4];
    while (sp) {
      Entry e = stack[--sp];
      if (e.tNear > best.t * kGrow) continue;
      uint32_t ref = e.ref;
      while (!isLeaf(ref)) {
        const NodeT& node = nodes_[ref];
        int m = testNode(node, rs, r.tMin, best.t, tNear) & childMask(node, r.mask);
        if (!m) goto pop;
        if constexpr (N == 2) {
          if (m == 3) {
            int nearI = tNear[1] < tNear[0] ? 1 : 0;
            stack[sp++] = {node.child[1 - nearI], tNear[1 - nearI]};
            ref = node.child[nearI];
          } else {
            ref = node.child[m >> 1];
          }
        } else {
          // The hit children, nearest last on the stack; descend into the nearest.
          int first = __builtin_ctz(m);
          m &= m - 1;
          if (!m) {
            ref = node.child[first];
            continue;
          }
          for (int mm = m; mm; mm &= mm - 1) prefetch(node.child[__builtin_ctz(mm)]);
          Entry hits[N];
          int h = 1;
          hits[0] = {node.child[first], tNear[first]};
          while (m) {
            int i = __builtin_ctz(m);
            m &= m - 1;
            Entry c{node.child[i], tNear[i]};
            int j = h++;
            while (j > 0 && hits[j - 1].tNear < c.tNear) hits[j] = hits[j - 1], --j;
            hits[j] = c;
          }
          for (int i = 0; i + 1 < h; ++i) stack[sp++] = hits[i];
          ref = hits[h - 1].ref;
        }
      }
      intersectLeaf(ray, r, r4, ref, best);
    pop:;
    }
    if (!best.found()) return false;
    hit.t = best.t;
    hit.u = best.u;
    hit.v = best.v;
    if (best.prim & kUserHit) {
      const Primitive& p = users_[best.prim & ~kUserHit];
      hit.geomId = p.geomId;
      hit.primId = p.primId;
      hit.ng = best.ng;
    } else {
      const Tri4& t = packs_[best.prim >> 2];
      int lane = best.prim & 3;
      hit.geomId = uint32_t(keys_[best.prim] >> 32);
      hit.primId = uint32_t(keys_[best.prim]);
      Vec3f p0 = t.vertex(lane, 0), p1 = t.vertex(lane, 1), p2 = t.vertex(lane, 2);
      hit.ng = cross(p1 - p0, p2 - p0);
    }
    return true;
  }

  bool occluded(const Ray& ray) const override {
    if (root_ == ~0u) return false;
    RayData r(ray);
    RaySlabs<K> rs(r, sceneBox_);
    RayTri4 r4(r);
    uint32_t stack[kStack];
    int sp = 0;
    stack[sp++] = root_;
    alignas(16) float tNear[N > 4 ? N : 4];
    while (sp) {
      uint32_t ref = stack[--sp];
      while (!isLeaf(ref)) {
        const NodeT& node = nodes_[ref];
        int m = testNode(node, rs, r.tMin, ray.tMax, tNear) & childMask(node, r.mask);
        if (!m) goto pop;
        // Nearest first here too: the nearest surface is the likeliest occluder.
        int first = __builtin_ctz(m);
        m &= m - 1;
        if (!m) {
          ref = node.child[first];
          continue;
        }
        uint32_t refs[N];
        float keys[N];
        int h = 1;
        refs[0] = node.child[first];
        keys[0] = tNear[first];
        while (m) {
          int i = __builtin_ctz(m);
          m &= m - 1;
          int j = h++;
          while (j > 0 && keys[j - 1] < tNear[i]) refs[j] = refs[j - 1], keys[j] = keys[j - 1], --j;
          refs[j] = node.child[i];
          keys[j] = tNear[i];
        }
        for (int i = 0; i + 1 < h; ++i) stack[sp++] = refs[i];
        ref = refs[h - 1];
      }
      if (occludedLeaf(ray, r, r4, ref)) return true;
    pop:;
    }
    return false;
  }

  std::string describe() const override {
    size_t bytes = size_t(nodeCount_.load()) * sizeof(NodeT) + packs_.size() * sizeof(Tri4) +
                   keys_.size() * sizeof(uint64_t) + users_.size() * sizeof(Primitive) +
                   userByGeom_.size() * sizeof(void*);
    return std::string("bvh (") + (K == 3 ? "aabb" : "slabs") + ", width " + std::to_string(N) +
           ", leaf_size " + std::to_string(s_.leafSize) + ", traversal_cost " + formatCost(s_.traversalCost) +
           ", " + std::to_string(s_.bins) + " bins): " + std::to_string(triangles_) + " triangles in " +
           std::to_string(packs_.size()) + " packs of 4, " + std::to_string(users_.size()) +
           " user primitives, " + std::to_string(nodeCount_.load()) + " nodes, depth " +
           std::to_string(depth_.load()) + ", " + bytesText(bytes);
  }

 private:
  static constexpr int kStack = 64 * (N - 1) + 64;
  static constexpr uint32_t kParallelGrain = 4096;

  // Starts loading a child that will be visited later (a node, or a leaf's first pack).
  LANCER_ACCEL_INLINE void prefetch(uint32_t ref) const {
    const char* p;
    if (!isLeaf(ref))
      p = reinterpret_cast<const char*>(&nodes_[ref]);
    else if (ref & kUserBit)
      return;
    else
      p = reinterpret_cast<const char*>(&packs_[leafFirst(ref)]);
    _mm_prefetch(p, _MM_HINT_T0);
    _mm_prefetch(p + 64, _MM_HINT_T0);
  }

  LANCER_ACCEL_INLINE void intersectLeaf(const Ray& ray, const RayData& r, const RayTri4& r4, uint32_t ref,
                                         HitRecord& best) const {
    uint32_t first = leafFirst(ref), count = leafCount(ref);
    if (ref & kUserBit) {
      for (uint32_t i = first; i < first + count; ++i) {
        const Primitive& p = users_[i];
        if (!(p.mask & r.mask)) continue;
        RayHit h;
        h.t = best.t;
        if (!userByGeom_[p.geomId]->intersect(p.primId, ray, h)) continue;
        best.t = h.t;
        best.prim = kUserHit | i;
        best.key = p.key();
        best.u = h.u;
        best.v = h.v;
        best.ng = h.ng;
      }
      return;
    }
    alignas(16) float t[4], u[4], v[4];
    for (uint32_t k = first; k < first + count; ++k) {
      const Tri4& pack = packs_[k];
      // The next float above best.t, so that an equal t reaches the tie-break.
      __m128 tMax = _mm_set1_ps(best.found() ? nextFloatUp(best.t) : best.t);
      int m = intersectTriangles4(r4, pack, tMax, t, u, v);
      while (m) {
        int lane = __builtin_ctz(m);
        m &= m - 1;
        uint32_t id = (k << 2) | uint32_t(lane);
        if (t[lane] > best.t || (t[lane] == best.t && keys_[id] > best.key)) continue;
        best.t = t[lane];
        best.prim = id;
        best.key = keys_[id];
        best.u = u[lane];
        best.v = v[lane];
      }
    }
  }

  LANCER_ACCEL_INLINE bool occludedLeaf(const Ray& ray, const RayData& r, const RayTri4& r4,
                                        uint32_t ref) const {
    uint32_t first = leafFirst(ref), count = leafCount(ref);
    if (ref & kUserBit) {
      for (uint32_t i = first; i < first + count; ++i) {
        const Primitive& p = users_[i];
        if ((p.mask & r.mask) && userByGeom_[p.geomId]->occluded(p.primId, ray)) return true;
      }
      return false;
    }
    alignas(16) float t[4], u[4], v[4];
    __m128 tMax = _mm_set1_ps(ray.tMax);
    for (uint32_t k = first; k < first + count; ++k)
      if (intersectTriangles4(r4, packs_[k], tMax, t, u, v)) return true;
    return false;
  }

  static int childMask(const NodeT& node, uint32_t rayMask) {
    int m = 0;
    for (int i = 0; i < N; ++i) m |= (node.mask[i] & rayMask) ? 1 << i : 0;
    return m;
  }

  Volume<K> primitiveVolume(uint32_t i) const {
    Volume<K> v;
    const Box& b = geometry_.bounds[i];
    for (int a = 0; a < 3; ++a) v.d[2 * a] = b.lo[a], v.d[2 * a + 1] = b.hi[a];
    if constexpr (K == 7) {
      const Primitive& p = geometry_.prims[i];
      Vec3d pts[8];
      int count = 0;
      if (!p.user) {
        pts[0] = Vec3d(p.p0), pts[1] = Vec3d(p.p1), pts[2] = Vec3d(p.p2);
        count = 3;
      } else {  // user geometry gives a box: its corners
        for (int c = 0; c < 8; ++c)
          pts[c] = Vec3d(c & 1 ? b.hi.x : b.lo.x, c & 2 ? b.hi.y : b.lo.y, c & 4 ? b.hi.z : b.lo.z);
        count = 8;
      }
      for (int k = 3; k < 7; ++k) {
        const double* n = kDiagonals[k - 3];
        double lo = kInf, hi = -kInf;
        for (int c = 0; c < count; ++c) {
          double d = n[0] * pts[c].x + n[1] * pts[c].y + n[2] * pts[c].z;
          lo = std::min(lo, d);
          hi = std::max(hi, d);
        }
        v.d[2 * k] = roundDown(lo);
        v.d[2 * k + 1] = roundUp(hi);
      }
    }
    return v;
  }

  Volume<K> rangeVolume(const std::vector<Ref>& refs, const Range& r) const {
    Volume<K> v;
    if constexpr (K == 3) {
      for (int a = 0; a < 3; ++a) v.d[2 * a] = r.bounds.lo[a], v.d[2 * a + 1] = r.bounds.hi[a];
    } else {
      v.clear();
      for (uint32_t i = r.begin; i < r.end; ++i) v.extend(primSlabs_[refs[i].id]);
    }
    return v;
  }

  uint16_t rangeMask(const std::vector<Ref>& refs, const Range& r) const {
    uint16_t m = 0;
    for (uint32_t i = r.begin; i < r.end; ++i) m |= geometry_.prims[refs[i].id].mask;
    return m;
  }

  // A leaf, or an inner node with up to N children, for the primitives of r.
  uint32_t buildRef(Builder& b, const Range& r, int depth) {
    Split split;
    if (!b.chooseSplit(r, depth, split)) {
      updateDepth(depth);
      return makeLeaf(r.begin, r.count());
    }
    return buildInner(b, r, split, depth);
  }

  uint32_t leafOrSubtree(Builder& b, const Range& r, bool leaf, int depth) {
    if (!leaf) return buildRef(b, r, depth);
    updateDepth(depth);
    return makeLeaf(r.begin, r.count());
  }

  uint32_t buildInner(Builder& b, const Range& r, const Split& firstSplit, int depth) {
    Range kids[N];
    bool leaf[N] = {};
    Split splits[N];
    bool decided[N] = {};
    b.partition(r, firstSplit, kids[0], kids[1]);
    int nk = 2;
    while (nk < N) {
      int j = -1;
      float area = -1;
      for (int i = 0; i < nk; ++i)
        if (!leaf[i] && kids[i].count() > 1 && kids[i].bounds.halfArea() > area)
          area = kids[i].bounds.halfArea(), j = i;
      if (j < 0) break;
      if (!decided[j]) {
        decided[j] = true;
        if (!b.chooseSplit(kids[j], depth + 1, splits[j])) {
          leaf[j] = true;
          continue;
        }
      }
      Range l, rr;
      b.partition(kids[j], splits[j], l, rr);
      kids[j] = l;
      kids[nk] = rr;
      decided[j] = decided[nk] = false;
      ++nk;
    }
    uint32_t index = nodeCount_++;
    NodeT& node = nodes_[index];
    uint32_t refs[N];
    int big = 0;
    for (int i = 0; i < nk; ++i) big += !leaf[i] && kids[i].count() > kParallelGrain;
    if (big > 1) {
      tbb::task_group tasks;
      for (int i = 0; i < nk; ++i)
        if (!leaf[i] && kids[i].count() > kParallelGrain)
          tasks.run([&, i] { refs[i] = buildRef(b, kids[i], depth + 1); });
      for (int i = 0; i < nk; ++i)
        if (leaf[i] || kids[i].count() <= kParallelGrain)
          refs[i] = leafOrSubtree(b, kids[i], leaf[i], depth + 1);
      tasks.wait();
    } else {
      for (int i = 0; i < nk; ++i) refs[i] = leafOrSubtree(b, kids[i], leaf[i], depth + 1);
    }
    const std::vector<Ref>& all = *currentRefs_;
    for (int i = 0; i < N; ++i) {
      Volume<K> v;
      if (i < nk) {
        v = rangeVolume(all, kids[i]);
        node.child[i] = refs[i];
        node.mask[i] = uint8_t(rangeMask(all, kids[i]));
      } else {
        v.clear();
        node.child[i] = makeLeaf(0, 1);
        node.mask[i] = 0;
      }
      for (int k = 0; k < 2 * K; ++k) node.slab[k][i] = v.d[k];
    }
    return index;
  }

  void updateDepth(int d) {
    int cur = depth_.load();
    while (d > cur && !depth_.compare_exchange_weak(cur, d)) {
    }
  }

  BuildSettings s_;
  SceneGeometry geometry_;  // during the build only
  std::vector<Volume<K>> primSlabs_;
  Box sceneBox_;  // of the triangles: bounds the distances in the leaves' test (RaySlabs)
  std::unique_ptr<NodeT[]> nodes_;
  std::vector<Tri4> packs_;
  std::vector<uint64_t> keys_;  // per lane of each pack: (geomId << 32) | primId
  std::vector<Primitive> users_;
  std::vector<const UserGeometry*> userByGeom_;
  size_t triangles_ = 0;
  std::atomic<uint32_t> nodeCount_{0};
  std::atomic<int> depth_{0};
  uint32_t root_ = ~0u;
  const std::vector<Ref>* currentRefs_ = nullptr;
};

std::unique_ptr<Accelerator> makeBvh(const Params& p, BuildContext&) {
  BuildSettings s;
  bool slabs = p.choice("bounding_volume", {"aabb", "slabs"}, "aabb") == "slabs";
  s.width = p.integer("width", 4, 2);
  if (s.width != 2 && s.width != 4) p.fail("width", "expected 2 or 4, got " + std::to_string(s.width));
  s.leafSize = p.integer("leaf_size", 16, 1);
  if (s.leafSize > kMaxLeaf) p.fail("leaf_size", "expected at most 16, got " + std::to_string(s.leafSize));
  s.bins = p.integer("bins", 16, 4);
  s.traversalCost = float(p.positive("traversal_cost", 2.0));
  if (s.bins > 64) p.fail("bins", "expected at most 64, got " + std::to_string(s.bins));
  if (slabs) {
    if (s.width == 2) return std::make_unique<Bvh<2, 7>>(s);
    return std::make_unique<Bvh<4, 7>>(s);
  }
  if (s.width == 2) return std::make_unique<Bvh<2, 3>>(s);
  return std::make_unique<Bvh<4, 3>>(s);
}

}  // namespace

}  // namespace lancer::accel

namespace lancer {
LANCER_REGISTER_TYPE(Accelerator, "bvh", accel::makeBvh);
}
