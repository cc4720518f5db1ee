// The pass "radiosity": bakes the diffuse light of the scene (seed 3.5) before the image,
// for the integrator "radiosity" to show. docs/radiosity.md is the user documentation.
//
//   "passes": [{"type": "radiosity", "solver": "hierarchical", "element_size": 20,
//               "bake": "lightmap", "lightmap": {"texels_per_unit": 0.5, "file": "cornell_lightmap.exr"}}]
//
// Keys (all optional):
//   solver            hierarchical (default), gauss_seidel, progressive
//   form_factors      rays (default), hemicube: how gauss_seidel and progressive form rows
//                     (hierarchical links always cast rays)
//   hemicube_resolution  cells a side of the hemicube's top face (128)
//   rays              point pairs per form factor, or per hierarchical link (16)
//   element_size      the longest element edge before solving, scene units (0: the patches)
//   subdivision       uniform (default) or adaptive: gauss_seidel and progressive split the
//                     elements whose corners differ from their own radiosity by more than
//                     gradient_threshold (0.05) of the mean radiosity, adaptive_passes (2) times
//   tolerance         residual (gauss_seidel, hierarchical) or unshot fraction (progressive) (1e-3)
//   max_iterations    sweeps, shots or gathers (0: 1000 sweeps or gathers, 10 shots an element)
//   link_tolerance    hierarchical: a link is refined while F B_j > link_tolerance mean B (0.001)
//   min_element_size  hierarchical: no element edge below it (0: 1/64 of the largest patch edge)
//   refinements       hierarchical: rounds of refine-and-solve after the first (3)
//   direct_samples    points an element for the lights that are not surfaces (4)
//   two_sided         bake both sides of every surface (false: the side of its normal)
//   bake              vertex (default: per vertex, Gouraud) or lightmap
//   lightmap          {texels_per_unit (0: from width), width (1024), padding (2), file}
//
// The pass runs only when the integrator shows the bake (integrator "radiosity"); the
// bake is cached under the content of the scene without its camera, film and frame, so
// that a camera move or a walkthrough reuses it.
#include <chrono>
#include <istream>

#include "core/effects/effects.h"
#include "core/error.h"
#include "core/passes/pass_cache.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/scene/scene.h"
#include "plugins/radiosity/bake.h"
#include "plugins/radiosity/solvers.h"

namespace lancer::radiosity {
namespace {

// The dense matrix of gauss_seidel: refused above this many bytes (the hierarchical solver
// needs no matrix).
constexpr uint64_t kMaxMatrixBytes = uint64_t(2) << 30;

class RadiosityPass final : public Pass {
 public:
  explicit RadiosityPass(const Params& p) {
    options_.solver = p.choice("solver", {"hierarchical", "gauss_seidel", "progressive"}, "hierarchical");
    options_.formFactors = p.choice("form_factors", {"rays", "hemicube"}, "rays");
    if (options_.solver == "hierarchical" && p.has("form_factors") && options_.formFactors == "hemicube")
      p.fail("form_factors",
             "the hierarchical solver casts rays for its links; hemicube rows go with "
             "gauss_seidel or progressive");
    options_.hemicubeResolution = p.integer("hemicube_resolution", 128, 2);
    if (options_.hemicubeResolution % 2 != 0 || options_.hemicubeResolution > 4096)
      p.fail("hemicube_resolution", "expected an even number of cells from 2 to 4096, got " +
                                        std::to_string(options_.hemicubeResolution));
    options_.rays = p.integer("rays", 16, 1);
    if (options_.rays > 65536)
      p.fail("rays", "expected at most 65536 rays, got " + std::to_string(options_.rays));
    meshing_.elementSize = float(p.nonNegative("element_size", 0));
    adaptive_ = p.choice("subdivision", {"uniform", "adaptive"}, "uniform") == "adaptive";
    gradientThreshold_ = float(p.positive("gradient_threshold", 0.05));
    adaptivePasses_ = p.integer("adaptive_passes", 2, 1);
    options_.tolerance = float(p.positive("tolerance", 1e-3));
    options_.maxIterations = p.integer("max_iterations", 0, 0);
    options_.linkTolerance = float(p.positive("link_tolerance", 0.001));
    options_.minElementSize = float(p.nonNegative("min_element_size", 0));
    options_.refinements = p.integer("refinements", 3, 0);
    options_.directSamples = p.integer("direct_samples", 4, 1);
    meshing_.twoSided = p.boolean("two_sided", false);
    mode_ = p.choice("bake", {"vertex", "lightmap"}, "vertex") == "lightmap" ? RadiosityBake::Mode::LightMap
                                                                             : RadiosityBake::Mode::Vertex;
    if (p.has("lightmap")) {
      if (mode_ != RadiosityBake::Mode::LightMap)
        p.fail("lightmap", "light-map settings need \"bake\": \"lightmap\"");
      Params lm = p.object("lightmap");
      lightMap_.texelsPerUnit = float(lm.nonNegative("texels_per_unit", 0));
      lightMap_.width = lm.integer("width", 1024, 16);
      if (lightMap_.width > 16384)
        lm.fail("width", "expected at most 16384 texels, got " + std::to_string(lightMap_.width));
      lightMap_.padding = lm.integer("padding", 2, 2);
      if (lightMap_.padding > 64)
        lm.fail("padding", "expected at most 64 texels, got " + std::to_string(lightMap_.padding));
      if (lm.has("file")) {
        file_ = lm.string("file");
        if (file_.extension() != ".exr")
          lm.fail("file", "light maps are written as OpenEXR: expected a .exr name");
      }
      lm.finish();
    }
    options_.seed = uint64_t(p.integer("seed", 0, 0));
  }

  void declareEffects(EffectsBuilder& b) const override {
    const std::string effect = "pass " + name;
    if (!b.handled("radiosity")) {
      b.decide(effect, false,
               "the integrator does not show a radiosity bake (the 'radiosity' integrator does)");
      return;
    }
    std::string what = options_.solver + " radiosity, " +
                       (options_.solver == "hierarchical" || options_.formFactors == "rays"
                            ? std::to_string(options_.rays) + " rays a form factor"
                            : "hemicube " + std::to_string(options_.hemicubeResolution) + "^2") +
                       ", baked " +
                       (mode_ == RadiosityBake::Mode::LightMap ? "into a light map" : "per vertex");
    b.decide(effect, true, what);
    b.request("radiosity", "the pass '" + name + "' bakes the diffuse light");
  }

  bool cacheable() const override { return true; }
  std::string cacheKey(const Scene& scene) const override {
    return ContentHash().add(contentKey(scene, *this)).add("radiosity bake 2").hex();
  }
  std::unique_ptr<PassResult> readResult(std::istream& in) const override {
    auto bake = RadiosityBake::read(in);
    if (bake) exportLightMap(*bake);
    return bake;
  }

  std::unique_ptr<PassResult> run(const Scene& scene, PassContext& ctx) const override {
    using Clock = std::chrono::steady_clock;
    auto t0 = Clock::now();
    Mesh mesh = buildMesh(scene, meshing_);
    if (mesh.patches.empty())
      throw Error(scene.name + ": pass '" + name +
                  "' (radiosity): no surface to bake (no triangle mesh with a diffuse or emitting material)");
    double meshSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    SolveStats stats;
    int passes = adaptive_ && options_.solver != "hierarchical" ? adaptivePasses_ + 1 : 1;
    int adaptiveSplits = 0;
    for (int pass = 0; pass < passes; ++pass) {
      checkMatrix(scene, mesh);
      SolveStats s = solve(scene, mesh, options_, &ctx);
      stats.formFactorSeconds += s.formFactorSeconds;
      stats.solveSeconds += s.solveSeconds;
      stats.formFactorRays += s.formFactorRays;
      stats.directRays += s.directRays;
      stats.iterations = s.iterations;
      stats.residual = s.residual;
      stats.links = s.links;
      stats.converged = s.converged;
      if (ctx.cancelled()) return nullptr;
      if (pass + 1 < passes) {
        int split = splitSteepElements(scene, mesh);
        adaptiveSplits += split;
        if (split == 0) break;
      }
    }
    auto t1 = Clock::now();
    auto bake = RadiosityBake::fromMesh(mesh, mode_, lightMap_);
    size_t leaves = mesh.leaves().size();
    nlohmann::ordered_json j;
    j["solver"] = options_.solver;
    if (options_.solver != "hierarchical") j["form_factors"] = options_.formFactors;
    j["patches"] = mesh.patches.size();
    j["elements"] = leaves;
    j["nodes"] = mesh.elements.size();
    j[options_.solver == "hierarchical" ? "links" : "form_factors_nonzero"] = stats.links;
    if (adaptive_) j["adaptive_splits"] = adaptiveSplits;
    j["iterations"] = stats.iterations;
    j[options_.solver == "progressive" ? "unshot_fraction" : "residual"] = stats.residual;
    j["converged"] = stats.converged;
    j["form_factor_rays"] = stats.formFactorRays;
    j["direct_rays"] = stats.directRays;
    j["seconds"] = {{"mesh", meshSeconds},
                    {"form_factors", stats.formFactorSeconds},
                    {"solve", stats.solveSeconds},
                    {"bake", std::chrono::duration<double>(Clock::now() - t1).count()}};
    if (mode_ == RadiosityBake::Mode::LightMap)
      j["lightmap"] = {{"width", bake->lightMap.width}, {"height", bake->lightMap.height}};
    if (!mesh.notes.empty()) j["notes"] = mesh.notes;
    bake->stats = j;
    exportLightMap(*bake);
    return bake;
  }

 private:
  void checkMatrix(const Scene& scene, const Mesh& mesh) const {
    if (options_.solver != "gauss_seidel") return;
    uint64_t n = mesh.leaves().size();
    uint64_t bytes = n * n * sizeof(float);
    if (bytes > kMaxMatrixBytes)
      throw Error(scene.name + ": pass '" + name + "' (radiosity): gauss_seidel needs the full " +
                  std::to_string(n) + " x " + std::to_string(n) + " form-factor matrix (" +
                  std::to_string(bytes >> 20) + " MiB, above the " + std::to_string(kMaxMatrixBytes >> 20) +
                  " MiB it may take); use \"solver\": \"hierarchical\", or larger elements (element_size)");
  }

  // Adaptive subdivision: splits the leaves whose corner values (the per-vertex radiosity)
  // differ from the leaf's own by more than gradientThreshold of the mean. Returns how many.
  int splitSteepElements(const Scene& scene, Mesh& mesh) const {
    auto corners = RadiosityBake::fromMesh(mesh, RadiosityBake::Mode::Vertex, lightMap_);
    std::vector<uint32_t> leaves = mesh.leaves();
    double mean = 0, area = 0;
    for (uint32_t e : leaves) {
      mean += maxComponent(mesh.elements[e].radiosity) * mesh.elements[e].area;
      area += mesh.elements[e].area;
    }
    mean = area > 0 ? mean / area : 0;
    const float limit = float(gradientThreshold_ * mean);
    int count = 0;
    for (uint32_t e : leaves) {
      const Element& n = mesh.elements[e];
      float steep = 0;
      for (const Color& c : corners->nodes[e].corner)
        steep = std::max(steep, maxComponent(abs(c + n.emission - n.radiosity)));
      float edge = std::max(mesh.edgeLength(n, 0), mesh.edgeLength(n, 1));
      if (steep > limit && n.depth < 40 && edge > 0) {
        uint32_t first = mesh.split(e);
        for (uint32_t c = first; c < first + 2; ++c)
          mesh.elements[c].reflectance =
              reflectanceAt(scene, mesh.patches[mesh.elements[c].patch], mesh.elements[c].centre);
        ++count;
      }
    }
    return count;
  }

  void exportLightMap(const RadiosityBake& bake) const {
    if (!file_.empty() && bake.mode == RadiosityBake::Mode::LightMap) writeLightMap(bake.lightMap, file_);
  }

  SolveOptions options_;
  MeshingOptions meshing_;
  bool adaptive_ = false;
  float gradientThreshold_ = 0.05f;
  int adaptivePasses_ = 2;
  RadiosityBake::Mode mode_ = RadiosityBake::Mode::Vertex;
  RadiosityBake::LightMapOptions lightMap_;
  std::filesystem::path file_;
};

}  // namespace
}  // namespace lancer::radiosity

LANCER_REGISTER_TYPE(Pass, "radiosity", [](const lancer::Params& p, lancer::BuildContext&) {
  return std::unique_ptr<lancer::Pass>(std::make_unique<lancer::radiosity::RadiosityPass>(p));
});
