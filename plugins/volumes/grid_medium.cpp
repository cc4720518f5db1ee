// The grid medium (see grid_medium.h for its keys and maths).
#include "plugins/volumes/grid_medium.h"

#include <openvdb/tools/Interpolation.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/effects/effects.h"
#include "core/geometry/shape.h"  // readTransform
#include "core/params/params.h"
#include "core/plugin/build_context.h"
#include "plugins/volumes/blackbody.h"
#include "plugins/volumes/majorant_grid.h"
#include "plugins/volumes/vdb_file.h"

namespace lancer {

namespace {

thread_local uint64_t tlsDensityLookups = 0;

// A grid placed in the scene: world point -> continuous index -> trilinear sample.
class PlacedGrid {
 public:
  PlacedGrid() = default;
  PlacedGrid(openvdb::FloatGrid::ConstPtr grid, const Transform& toWorld) : grid_(std::move(grid)) {
    // OpenVDB's matrices act on row vectors (p' = p M, translation in the last row);
    // lancer's Transform is row-major acting on columns: the transpose.
    openvdb::Mat4d m = grid_->transform().baseMap()->getAffineMap()->getMat4();
    std::array<double, 16> rowMajor;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) rowMajor[r * 4 + c] = m(c, r);
    indexToWorld_ = toWorld * Transform(rowMajor);
    worldToIndex_ = indexToWorld_.inverse();
  }
  explicit operator bool() const { return grid_ != nullptr; }
  const openvdb::FloatGrid& grid() const { return *grid_; }
  const Transform& worldToIndex() const { return worldToIndex_; }
  const Transform& indexToWorld() const { return indexToWorld_; }
  // An accessor not registered with the tree (no lock, no registry): one per lookup, so
  // that lookups from any thread are safe; the eight voxels of one sample share its cache.
  float sampleIndex(const openvdb::Vec3d& index) const {
    auto accessor = grid_->getConstUnsafeAccessor();
    return openvdb::tools::BoxSampler::sample(accessor, index);
  }
  float sampleWorld(const Vec3f& p) const {
    Vec3d q = worldToIndex_.point(Vec3d(p));
    return sampleIndex(openvdb::Vec3d(q.x, q.y, q.z));
  }

 private:
  openvdb::FloatGrid::ConstPtr grid_;
  Transform indexToWorld_, worldToIndex_;
};

// x where positive, else 0 (NaN included, which std::max(x, 0) would keep).
inline float positive(float x) {
  return x > 0 ? x : 0.f;
}

openvdb::Vec3d toVdb(const Vec3d& v) {
  return {v.x, v.y, v.z};
}

class GridMedium final : public Medium {
 public:
  // box: MajorantGrid::positiveBox of the density grid (computed once by the caller, who
  // reserves the majorant grid's memory from it).
  GridMedium(VolumeGrids grids, GridMediumOptions options, const openvdb::CoordBBox& box)
      : options_(std::move(options)),
        density_(grids.density, options_.toWorld),
        majorants_(*grids.density, box, options_.majorantCell, options_.residualRatio && !options_.rayMarch),
        source_(grids.source) {
    if (grids.temperature) temperature_ = PlacedGrid(grids.temperature, options_.toWorld);
    if (grids.emission) emission_ = PlacedGrid(grids.emission, options_.toWorld);
    sigmaTPerDensity_ = (options_.sigmaA + options_.sigmaS) * options_.scale;
    Vec3d unit = density_.indexToWorld().vector(Vec3d(1, 0, 0));
    voxelSize_ = float(length(unit));
    emits_ = (temperature_ || emission_) && !isBlack(options_.sigmaA) && options_.scale > 0;
    if (options_.autoMajorant && !options_.rayMarch) {
      float fraction =
          majorants_.globalMaximum() > 0 ? majorants_.meanMaximum() / majorants_.globalMaximum() : 0;
      options_.globalMajorant = fraction > kAutoGlobalAbove;
      char buf[200];
      std::snprintf(
          buf, sizeof buf,
          "majorant auto: %s (the cells' mean majorant is %.0f%% of the largest; global above %.0f%%)",
          options_.globalMajorant ? "global" : "grid", 100 * fraction, 100 * kAutoGlobalAbove);
      autoChoice_ = buf;
    }
  }

  const std::string& autoChoice() const { return autoChoice_; }

  void majorants(const Vec3f& origin, const Vec3f& direction, float tMax,
                 MajorantVisitor& visitor) const override {
    if (isBlack(sigmaTPerDensity_)) return;
    const Transform& toIndex = density_.worldToIndex();
    openvdb::Vec3d o = toVdb(toIndex.point(Vec3d(origin))), d = toVdb(toIndex.vector(Vec3d(direction)));
    double t0, t1;
    // Clipping first: an empty grid, or a ray that misses the box, costs no lookup, and
    // a semi-infinite ray walks only the cells it crosses.
    if (!majorants_.clip(o, d, std::isfinite(tMax) ? double(tMax) : 1e30, t0, t1)) return;
    if (options_.rayMarch) return march(origin, direction, o, d, t0, t1, visitor);
    MajorantSegment s;
    if (options_.globalMajorant) {
      s.t0 = float(t0);
      s.t1 = float(t1);
      s.sigmaMajorant = sigmaTPerDensity_ * majorants_.globalMaximum();
      visitor.visit(s);
      return;
    }
    majorants_.walk(o, d, t0, t1, [&](double ta, double tb, float maxDensity, float minDensity) {
      s.t0 = float(ta);
      s.t1 = float(tb);
      s.sigmaMajorant = sigmaTPerDensity_ * maxDensity;
      s.sigmaControl = sigmaTPerDensity_ * minDensity;
      return visitor.visit(s);
    });
  }

  MediumProperties at(const Vec3f& p) const override {
    ++tlsDensityLookups;
    return coefficients(positive(density_.sampleWorld(p)), p);
  }
  const PhaseFunction& phase() const override { return *options_.phase; }
  bool scatters() const override { return !isBlack(options_.sigmaS) && options_.scale > 0; }
  bool emits() const override { return emits_; }

  std::string describe() const override {
    char buf[512];
    std::snprintf(
        buf, sizeof buf,
        "grid from %s: %llu active voxels of %g, density x %g, sigma_a %g %g %g, sigma_s %g %g %g per "
        "unit, %s, %s%s",
        source_.c_str(), (unsigned long long)density_.grid().activeVoxelCount(), voxelSize_, options_.scale,
        options_.sigmaA.x, options_.sigmaA.y, options_.sigmaA.z, options_.sigmaS.x, options_.sigmaS.y,
        options_.sigmaS.z, options_.phase->describe().c_str(), tracking().c_str(), emits_ ? ", emits" : "");
    return buf;
  }

  const MajorantGrid& majorantGrid() const { return majorants_; }

  void declareEffects(EffectsBuilder& b, const std::string& where) const override {
    std::string how = tracking();
    if (!options_.rayMarch)
      how += options_.residualRatio ? ", residual ratio tracking on shadow rays"
                                    : ", ratio tracking on shadow rays";
    b.request("media", "{}: " + how + (emits_ ? ", emission" : ""), "'" + name + "' " + where);
  }

 private:
  static std::string fmt(float v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
  }

  // How the medium is integrated, for describe() and the report's effect.
  std::string tracking() const {
    if (options_.rayMarch)
      return "fixed-step ray marching, " + fmt(options_.stepVoxels) +
             " voxels a step (biased: the midpoint rule)";
    if (options_.globalMajorant) return "delta tracking against one global majorant";
    openvdb::Coord n = majorants_.dims();
    return "delta tracking against a " + std::to_string(n.x()) + "x" + std::to_string(n.y()) + "x" +
           std::to_string(n.z()) + " majorant grid of " + std::to_string(majorants_.cellVoxels()) +
           "-voxel cells (DDA)";
  }

  // The coefficients at world point p, whose density (clamped) is `density`.
  MediumProperties coefficients(float density, const Vec3f& p) const {
    MediumProperties mp;
    mp.sigmaA = options_.sigmaA * (options_.scale * density);
    mp.sigmaS = options_.sigmaS * (options_.scale * density);
    if (emits_ && density > 0) mp.emission = emissionAt(p);
    return mp;
  }

  Color emissionAt(const Vec3f& p) const {
    Color le(0.f);
    if (emission_) le += options_.emission * positive(emission_.sampleWorld(p));
    if (temperature_) {
      float kelvin = temperature_.sampleWorld(p) * options_.temperatureScale + options_.temperatureOffset;
      le += blackbodyRadiance(kelvin) * options_.blackbodyScale;
    }
    return le;
  }

  // The biased baseline: steps of stepVoxels (in index units, so t advances by
  // step / |d|), each a uniform segment with the coefficients at its midpoint. The ray is
  // given in the world (origin, direction) and in index space (o, d), with the same t.
  void march(const Vec3f& origin, const Vec3f& direction, const openvdb::Vec3d& o, const openvdb::Vec3d& d,
             double t0, double t1, MajorantVisitor& visitor) const {
    const double dt = options_.stepVoxels / d.length();
    MediumProperties props;
    MajorantSegment s;
    s.uniform = &props;
    for (double t = t0; t < t1; t += dt) {
      double end = std::min(t + dt, t1), mid = 0.5 * (t + end);
      ++tlsDensityLookups;
      float density = positive(density_.sampleIndex(o + d * mid));
      if (!(density > 0)) continue;
      props = coefficients(density, origin + direction * float(mid));
      s.t0 = float(t);
      s.t1 = float(end);
      s.sigmaMajorant = s.sigmaControl = props.sigmaA + props.sigmaS;
      if (!visitor.visit(s)) return;
    }
  }

  GridMediumOptions options_;
  PlacedGrid density_, temperature_, emission_;
  MajorantGrid majorants_;
  std::string source_;
  Color sigmaTPerDensity_;
  float voxelSize_ = 1;
  bool emits_ = false;
  std::string autoChoice_;  // why "auto" chose what it chose, for the report
};

}  // namespace

uint64_t densityLookupsOnThisThread() {
  return tlsDensityLookups;
}

GridMediumOptions readGridMediumOptions(const Params& params) {
  GridMediumOptions o;
  o.scale = float(params.nonNegative("scale", 1.0));
  o.sigmaA = params.color("sigma_a", Color(0.f));
  o.sigmaS = params.color("sigma_s", Color(1.f));
  o.emission = params.color("emission", Color(1.f));
  o.temperatureScale = float(params.nonNegative("temperature_scale", 1.0));
  o.temperatureOffset = float(params.number("temperature_offset", 0.0));
  o.blackbodyScale = float(params.nonNegative("blackbody_scale", 1.0));
  o.phase = readPhaseFunction(params, "phase");
  o.toWorld = readTransform(params, "transform");
  if (o.toWorld.determinant() == 0) params.fail("transform", "is singular (determinant 0)");
  const std::string majorant = params.choice("majorant", {"auto", "grid", "global"}, "auto");
  o.autoMajorant = majorant == "auto";
  o.globalMajorant = majorant == "global";
  o.majorantCell = params.integer("majorant_cell", 8, 1);
  if (o.majorantCell > 4096) params.fail("majorant_cell", "must be at most 4096 voxels");
  o.residualRatio =
      params.choice("shadow_tracking", {"residual_ratio", "ratio"}, "residual_ratio") == "residual_ratio";
  o.rayMarch = params.choice("integration", {"tracking", "ray_march"}, "tracking") == "ray_march";
  o.stepVoxels = float(params.positive("step", 0.5));
  // A step far below a voxel would not advance t at all in float (and buys nothing over
  // the trilinear interpolant's own resolution); far above one, it skips the grid.
  if (o.stepVoxels < 1e-3f || o.stepVoxels > 1e3f)
    params.fail("step", "expected 0.001 to 1000 voxels, got " + describeJson(params.raw("step")));
  if (!std::isfinite(o.scale * maxComponent(o.sigmaA + o.sigmaS)))
    params.fail("scale", "scale x (sigma_a + sigma_s) overflows a float");
  if (params.has("step") && !o.rayMarch)
    params.fail("step", "is the ray-march step: set \"integration\": \"ray_march\"");
  return o;
}

std::unique_ptr<Medium> makeGridMedium(VolumeGrids grids, GridMediumOptions options, const Params& params,
                                       BuildContext& context) {
  if (!grids.density) params.fail("", "has no density grid");
  // The transforms the sampling relies on; the values were checked by whoever made the
  // grids (readVdbGrids for a file, the rasterizer from finite particles).
  for (const openvdb::FloatGrid::ConstPtr* g : {&grids.density, &grids.temperature, &grids.emission}) {
    if (!*g) continue;
    std::string problem = checkGridTransform(**g);
    if (!problem.empty()) params.fail("", "grid '" + (*g)->getName() + "': " + problem);
  }
  if (grids.density->background() != 0)
    params.fail("", "density grid '" + grids.density->getName() + "' has background " +
                        std::to_string(grids.density->background()) +
                        "; lancer's media are empty outside their grids (background 0)");
  const openvdb::CoordBBox box = MajorantGrid::positiveBox(*grids.density);
  context.reserveMemory(params, "", MajorantGrid::bytesFor(box, options.majorantCell), "majorant grid");
  auto start = std::chrono::steady_clock::now();
  if ((grids.emission || grids.temperature) && isBlack(options.sigmaA))
    context.note(params.path() + ": emits nothing: sigma_a is 0 (a medium emits sigma_a Le per unit length)");
  auto medium = std::make_unique<GridMedium>(std::move(grids), std::move(options), box);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const MajorantGrid& majorants = medium->majorantGrid();
  openvdb::Coord n = majorants.dims();
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s: majorant grid %dx%dx%d cells of %d voxels built in %.3f s",
                params.path().c_str(), n.x(), n.y(), n.z(), majorants.cellVoxels(), seconds);
  context.note(buf + (medium->autoChoice().empty() ? std::string() : "; " + medium->autoChoice()));
  return medium;
}

}  // namespace lancer
