// "grid": a uniform grid walked with the 3DDA of Fujimoto et al. (1986; section
// 3.4.4.4 of the seed) in the form of Amanatides and Woo (1987).
//
//   "accelerator": {"type": "grid", "density": 4}
//   "accelerator": {"type": "grid", "resolution": [64, 64, 16]}
//
// density     lambda: about lambda * N cells for N primitives (default 4), shaped like the
//             scene's bounds (cubic cells); flat axes get one cell.
// resolution  one integer (every axis) or three; overrides density. At most 1024 per axis
//             and 2^25 cells.
// bounds      [x0, y0, z0, x1, y1, z1]: the grid's box (default: the scene's bounds,
//             slightly enlarged); must contain every primitive. With it, tests know
//             exactly where the cell boundaries are.
//
// Each cell lists the primitives that touch it (enlarged by SceneGeometry::cellMargin(),
// decided in double). The walk starts in the cell of the ray's first point in the grid,
// then steps to the neighbour across the plane the ray leaves by: the parameters of the
// next plane per axis are computed from the plane's own coordinate (not accumulated),
// so every cell's interval is computed the same way by every ray that crosses it.
// Mailboxing: a primitive listed in several cells is tested once per ray (per-thread
// stamps, common.h). The early exit: a hit ends the walk only if it lies inside the
// current cell (t <= the cell's exit, less a tolerance); a hit beyond it is kept, and a
// nearer primitive in a later cell can still replace it.
#include <tbb/parallel_for.h>

#include <memory>

#include "core/error.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/scene/scene.h"
#include "plugins/accel/common.h"

namespace lancer::accel {

namespace {

struct GridSettings {
  double density = 4;
  int resolution[3] = {0, 0, 0};  // 0: from density
  bool hasBounds = false;
  Box bounds;
};

constexpr int kMaxResolution = 1024;
constexpr uint64_t kMaxCells = uint64_t(1) << 25;

class Grid final : public Accelerator {
 public:
  explicit Grid(const GridSettings& s) : s_(s), id_(newAcceleratorId()) {}

  void build(const Scene& scene) override {
    g_ = SceneGeometry::gather(scene, "grid");
    cellStart_.clear();
    refs_.clear();
    if (g_.prims.empty()) return;
    margin_ = g_.cellMargin();
    if (s_.hasBounds) {
      lo_ = s_.bounds.lo;
      hi_ = s_.bounds.hi;
      for (int a = 0; a < 3; ++a)
        if (g_.sceneBounds.lo[a] < lo_[a] || g_.sceneBounds.hi[a] > hi_[a])
          throw Error("grid: bounds do not contain the scene's primitives");
    } else {
      lo_ = g_.sceneBounds.lo - Vec3f(4 * margin_);
      hi_ = g_.sceneBounds.hi + Vec3f(4 * margin_);
    }
    chooseResolution();
    for (int a = 0; a < 3; ++a) {
      planes_[a].resize(res_[a] + 1);
      for (int k = 0; k <= res_[a]; ++k)
        planes_[a][k] = float(double(lo_[a]) + (double(hi_[a]) - double(lo_[a])) * k / res_[a]);
      planes_[a][0] = lo_[a];
      planes_[a][res_[a]] = hi_[a];
    }
    fill();
  }

  bool intersect(const Ray& ray, RayHit& hit) const override {
    if (cellStart_.empty()) return false;
    RayData r(ray);
    HitRecord best;
    best.t = ray.tMax;
    walk<false>(ray, r, best);
    if (!best.found()) return false;
    fillHit(best, g_.prims[best.prim], hit);
    return true;
  }

  bool occluded(const Ray& ray) const override {
    if (cellStart_.empty()) return false;
    RayData r(ray);
    HitRecord best;
    best.t = ray.tMax;
    return walk<true>(ray, r, best);
  }

  std::string describe() const override {
    size_t bytes = cellStart_.size() * sizeof(uint32_t) + refs_.size() * sizeof(uint32_t) +
                   g_.prims.size() * sizeof(Primitive) + g_.userByGeom.size() * sizeof(void*) +
                   (planes_[0].size() + planes_[1].size() + planes_[2].size()) * sizeof(float);
    return "grid (" + std::to_string(res_[0]) + " x " + std::to_string(res_[1]) + " x " +
           std::to_string(res_[2]) + "): " + std::to_string(g_.prims.size()) + " primitives, " +
           std::to_string(cells()) + " cells, " + std::to_string(refs_.size()) + " references, " +
           bytesText(bytes);
  }

 private:
  size_t cells() const { return size_t(res_[0]) * res_[1] * res_[2]; }

  void chooseResolution() {
    if (s_.resolution[0] > 0) {
      for (int a = 0; a < 3; ++a) res_[a] = s_.resolution[a];
      return;
    }
    Vec3f e = hi_ - lo_;
    float big = maxComponent(e);
    double product = 1;
    int k = 0;
    for (int a = 0; a < 3; ++a)
      if (e[a] > 1e-3f * big) product *= e[a], ++k;
    double perUnit = std::pow(s_.density * double(g_.prims.size()) / product, 1.0 / k);
    uint64_t total = 1;
    for (int a = 0; a < 3; ++a) {
      res_[a] =
          e[a] > 1e-3f * big ? int(std::clamp(std::round(e[a] * perUnit), 1.0, double(kMaxResolution))) : 1;
      total *= res_[a];
    }
    while (total > kMaxCells) {  // keep the shape, fewer cells
      total = 1;
      for (int a = 0; a < 3; ++a) {
        res_[a] = std::max(1, int(res_[a] * 0.8));
        total *= res_[a];
      }
    }
  }

  // The cell of coordinate x along axis a (clamped to the grid), exact against planes_.
  int cellOf(int a, float x) const {
    const std::vector<float>& p = planes_[a];
    int n = res_[a];
    float rel = (x - lo_[a]) / (hi_[a] - lo_[a]) * float(n);
    int i = std::isfinite(rel) ? int(std::clamp(rel, 0.0f, float(n - 1))) : 0;
    while (i > 0 && x < p[i]) --i;
    while (i < n - 1 && x >= p[i + 1]) ++i;
    return i;
  }

  // Cells each primitive touches: counted, then listed (both in parallel).
  void fill() {
    const size_t n = g_.prims.size(), nc = cells();
    std::vector<std::atomic<uint32_t>> counts(nc);
    for (auto& c : counts) c.store(0, std::memory_order_relaxed);
    auto forCells = [&](uint32_t i, auto&& fn) {
      const Box& b = g_.bounds[i];
      int i0[3], i1[3];
      for (int a = 0; a < 3; ++a) {
        i0[a] = cellOf(a, b.lo[a] - margin_);
        i1[a] = cellOf(a, b.hi[a] + margin_);
      }
      bool single = i0[0] == i1[0] && i0[1] == i1[1] && i0[2] == i1[2];
      for (int z = i0[2]; z <= i1[2]; ++z)
        for (int y = i0[1]; y <= i1[1]; ++y)
          for (int x = i0[0]; x <= i1[0]; ++x) {
            if (!single) {
              Vec3f clo(planes_[0][x], planes_[1][y], planes_[2][z]),
                  chi(planes_[0][x + 1], planes_[1][y + 1], planes_[2][z + 1]);
              if (!primitiveOverlapsBox(g_, i, clo - Vec3f(margin_), chi + Vec3f(margin_))) continue;
            }
            fn((size_t(z) * res_[1] + y) * res_[0] + x);
          }
    };
    tbb::parallel_for(size_t(0), n, [&](size_t i) {
      forCells(uint32_t(i), [&](size_t c) { counts[c].fetch_add(1, std::memory_order_relaxed); });
    });
    cellStart_.assign(nc + 1, 0);
    uint64_t sum = 0;
    for (size_t c = 0; c < nc; ++c) {
      cellStart_[c] = uint32_t(sum);
      sum += counts[c].load(std::memory_order_relaxed);
      if (sum >= 0xffffffffull) throw Error("grid: more than 2^32 references; lower the density");
    }
    cellStart_[nc] = uint32_t(sum);
    refs_.assign(sum, 0);
    for (size_t c = 0; c < nc; ++c) counts[c].store(cellStart_[c], std::memory_order_relaxed);
    tbb::parallel_for(size_t(0), n, [&](size_t i) {
      forCells(uint32_t(i),
               [&](size_t c) { refs_[counts[c].fetch_add(1, std::memory_order_relaxed)] = uint32_t(i); });
    });
    // The order within a cell does not change which hit is found (ties go to the smaller
    // key), but sorted lists keep the build deterministic.
    tbb::parallel_for(size_t(0), nc, [&](size_t c) {
      std::sort(refs_.begin() + cellStart_[c], refs_.begin() + cellStart_[c + 1]);
    });
  }

  template <bool Any>
  bool walk(const Ray& ray, const RayData& r, HitRecord& best) const {
    float t0, t1;
    if (!intersectBox(r, lo_, hi_, r.tMin, ray.tMax, t0, t1)) return false;
    // Walk from the entry point: plane parameters are then computed from a nearby point.
    const Vec3f o = t0 > 0 ? r.o + r.d * t0 : r.o;
    const ExitTolerance tol = exitTolerance(g_, r.d);
    const float end = t1 - t0;
    int cell[3], step[3];
    float next[3];
    for (int a = 0; a < 3; ++a) {
      cell[a] = cellOf(a, o[a]);
      if (r.d[a] == 0) {
        step[a] = 0;
        next[a] = kInf;
      } else {
        step[a] = r.sign[a] ? -1 : 1;
        next[a] = (planes_[a][cell[a] + (r.sign[a] ? 0 : 1)] - o[a]) * r.inv[a];
      }
    }
    Mailbox& mb = Mailbox::begin(id_, g_.prims.size());
    for (;;) {
      size_t c = (size_t(cell[2]) * res_[1] + cell[1]) * res_[0] + cell[0];
      int axis = next[0] <= next[1] ? (next[0] <= next[2] ? 0 : 2) : (next[1] <= next[2] ? 1 : 2);
      float exit = next[axis];
      for (uint32_t k = cellStart_[c]; k < cellStart_[c + 1]; ++k) {
        uint32_t i = refs_[k];
        if (!mb.first(i)) continue;
        if constexpr (Any) {
          if (occludedPrimitive(r, ray, g_.prims[i], g_, ray.tMax)) return true;
        } else {
          intersectPrimitive(r, ray, g_.prims[i], i, g_, best);
        }
      }
      float exitGlobal = t0 + exit;
      if (!Any && best.found() && best.t <= exitGlobal - tol.tol(exitGlobal))
        return true;                                     // inside this cell
      if (!(exit < end)) break;                          // left the grid
      if (exitGlobal > best.t + tol.tol(best.t)) break;  // the next cell lies beyond the closest hit
      cell[axis] += step[axis];
      if (cell[axis] < 0 || cell[axis] >= res_[axis]) break;
      next[axis] = (planes_[axis][cell[axis] + (r.sign[axis] ? 0 : 1)] - o[axis]) * r.inv[axis];
    }
    return Any ? false : best.found();
  }

  GridSettings s_;
  uint64_t id_;
  SceneGeometry g_;
  Vec3f lo_, hi_;
  int res_[3] = {1, 1, 1};
  std::vector<float> planes_[3];
  std::vector<uint32_t> cellStart_, refs_;
  float margin_ = 0;
};

std::unique_ptr<Accelerator> makeGrid(const Params& p, BuildContext&) {
  GridSettings s;
  s.density = p.positive("density", 4.0);
  if (p.has("resolution")) {
    const Json& v = p.raw("resolution");
    auto bad = [&] {
      p.fail("resolution", "expected an integer from 1 to 1024 or three of them, got " + describeJson(v));
    };
    std::vector<Json> items =
        v.is_array() ? std::vector<Json>(v.begin(), v.end()) : std::vector<Json>{v, v, v};
    if (items.size() != 3) bad();
    uint64_t total = 1;
    for (int a = 0; a < 3; ++a) {
      if (!items[a].is_number_integer() || items[a].get<int64_t>() < 1 ||
          items[a].get<int64_t>() > kMaxResolution)
        bad();
      s.resolution[a] = int(items[a].get<int64_t>());
      total *= uint64_t(s.resolution[a]);
    }
    if (total > kMaxCells) p.fail("resolution", "expected at most 2^25 cells, got " + std::to_string(total));
  }
  s.hasBounds = readBoundsParameter(p, s.bounds);
  return std::make_unique<Grid>(s);
}

}  // namespace

}  // namespace lancer::accel

namespace lancer {
LANCER_REGISTER_TYPE(Accelerator, "grid", accel::makeGrid);
}
