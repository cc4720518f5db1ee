#include "plugins/radiosity/solvers.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.h"
#include "core/integrators/shadow_rays.h"
#include "core/passes/pass.h"
#include "core/scene/scene.h"

namespace lancer::radiosity {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

bool cancelled(PassContext* ctx) {
  return ctx && ctx->cancelled();
}

double norm1(const Color& c) {
  return double(std::abs(c.x)) + std::abs(c.y) + std::abs(c.z);
}

// A unit vector perpendicular to n: the hemicube's rotation about n.
Vec3f perpendicular(const Vec3f& n) {
  Vec3f s, t;
  orthonormalBasis(n, s, t);
  return s;
}

// One row F_i. over the leaves: by the hemicube at i's centre, or by the pair estimator.
class RowSource {
 public:
  RowSource(const Mesh& mesh, const std::vector<uint32_t>& leaves, const SolveOptions& options,
            const Visibility& vis)
      : mesh_(mesh), leaves_(leaves), options_(options), vis_(vis), hemicubes_([&options] {
          return Hemicube(options.hemicubeResolution);
        }) {
    if (options.formFactors == "hemicube") polygons_ = hemicubePolygons(mesh, leaves);
  }

  void row(size_t k, float* out) const {
    std::fill(out, out + leaves_.size(), 0.0f);
    const Element& e = mesh_.elements[leaves_[k]];
    const Vec3f n = mesh_.patches[e.patch].normal;
    if (options_.formFactors == "hemicube") {
      thread_local std::vector<float> factors;
      factors.assign(leaves_.size(), 0.0f);
      // The near plane clips the element's own plane (its neighbours on the same surface)
      // and nothing the element could see: a thousandth of its size.
      float near = std::max(1e-3f * std::sqrt(e.area), 1e-7f);
      hemicubes_.local().formFactors(e.centre, n, perpendicular(n), polygons_, near, factors);
      // (Elements are one-sided polygons: one seen from behind, a light's back from the
      // ceiling above it, shades the cells it covers and gets no form factor.)
      factors[k] = 0;
      std::copy(factors.begin(), factors.end(), out);
      return;
    }
    // In parallel too: a progressive shot forms one row at a time (nested in the matrix's
    // parallel rows, TBB shares the threads).
    tbb::parallel_for(size_t(0), leaves_.size(), [&](size_t j) {
      if (j == k) return;
      const Element& f = mesh_.elements[leaves_[j]];
      if (!facing(mesh_, e, f)) return;
      out[j] = formFactor(mesh_, leaves_[k], leaves_[j], options_.rays, options_.seed, vis_);
    });
  }

 private:
  const Mesh& mesh_;
  const std::vector<uint32_t>& leaves_;
  const SolveOptions& options_;
  const Visibility& vis_;
  std::vector<HemicubePolygon> polygons_;
  mutable tbb::enumerable_thread_specific<Hemicube> hemicubes_;
};

// Internal nodes' radiosity, reflectance and direct light as the area-weighted means of
// their children (the "pull" of push-pull), for lookups and for gathering from them.
Color pull(Mesh& mesh, uint32_t e) {
  Element& n = mesh.elements[e];
  if (n.leaf()) return n.radiosity;
  Color a = pull(mesh, uint32_t(n.child)), b = pull(mesh, uint32_t(n.child + 1));
  const Element &ca = mesh.elements[n.child], &cb = mesh.elements[n.child + 1];
  float w = ca.area + cb.area;
  Element& m = mesh.elements[e];  // (the recursion did not grow the vector)
  if (w > 0) {
    m.radiosity = (a * ca.area + b * cb.area) / w;
    m.reflectance = (ca.reflectance * ca.area + cb.reflectance * cb.area) / w;
    m.direct = (ca.direct * ca.area + cb.direct * cb.area) / w;
  }
  return m.radiosity;
}
void pullAll(Mesh& mesh) {
  for (const Patch& p : mesh.patches) pull(mesh, p.root);
}

void initialise(Mesh& mesh, const std::vector<uint32_t>& leaves) {
  for (uint32_t e : leaves) {
    Element& n = mesh.elements[e];
    n.radiosity = n.emission + n.reflectance * n.direct;
  }
}

SolveStats gaussSeidel(Mesh& mesh, const std::vector<uint32_t>& leaves, const std::vector<float>& F,
                       const SolveOptions& options, PassContext* ctx) {
  SolveStats stats;
  const size_t n = leaves.size();
  initialise(mesh, leaves);
  const int sweeps = options.maxIterations > 0 ? options.maxIterations : 1000;
  for (stats.iterations = 0; stats.iterations < sweeps; ++stats.iterations) {
    if (cancelled(ctx)) return stats;
    // One sweep: each B_i from the newest values of the others (the seed's Gauss-Seidel).
    for (size_t i = 0; i < n; ++i) {
      const float* row = &F[i * n];
      Color sum(0.f);
      for (size_t j = 0; j < n; ++j)
        if (row[j] != 0) sum += mesh.elements[leaves[j]].radiosity * row[j];
      Element& e = mesh.elements[leaves[i]];
      e.radiosity = e.emission + e.reflectance * (e.direct + sum);
    }
    stats.residual = residual(mesh, leaves, F);
    if (stats.residual < options.tolerance) {
      stats.converged = true;
      ++stats.iterations;
      break;
    }
  }
  for (float f : F) stats.links += f != 0;
  return stats;
}

SolveStats progressive(Mesh& mesh, const std::vector<uint32_t>& leaves, const RowSource& rows,
                       const SolveOptions& options, PassContext* ctx, double& formFactorSeconds) {
  SolveStats stats;
  const size_t n = leaves.size();
  initialise(mesh, leaves);
  std::vector<Color> unshot(n);
  double total = 0, remaining = 0, area = 0;
  Color rhoArea(0.f);
  for (size_t i = 0; i < n; ++i) {
    const Element& e = mesh.elements[leaves[i]];
    unshot[i] = e.radiosity;
    total += norm1(unshot[i]) * e.area;
    area += e.area;
    rhoArea += e.reflectance * e.area;
  }
  remaining = total;
  std::vector<float> row(n);
  int64_t reported = 0;
  if (ctx) ctx->setTotal(1000);
  // max_iterations counts shots; 0 (the default) allows 10 a element: reaching 1e-3 takes
  // about 4.5 shots a element in the Cornell box, and a fixed 1,000 stopped at an unshot
  // fraction of 0.15-0.37, which the ambient term then overestimates in an open scene.
  const int maxShots =
      options.maxIterations > 0 ? options.maxIterations : int(std::min<size_t>(10 * n + 100, 1u << 30));
  for (stats.iterations = 0; stats.iterations < maxShots; ++stats.iterations) {
    if (cancelled(ctx)) return stats;
    if (total <= 0 || remaining / total < options.tolerance) {
      stats.converged = true;
      break;
    }
    // The shooter: the most unshot power (radiosity times area).
    size_t best = 0;
    double bestPower = -1;
    for (size_t i = 0; i < n; ++i) {
      double p = norm1(unshot[i]) * mesh.elements[leaves[i]].area;
      if (p > bestPower) bestPower = p, best = i;
    }
    auto t0 = Clock::now();
    rows.row(best, row.data());
    formFactorSeconds += since(t0);
    const Color shot = unshot[best];
    const float shooterArea = mesh.elements[leaves[best]].area;
    unshot[best] = Color(0.f);
    // Receivers in parallel: each j is written by one task.
    tbb::parallel_for(size_t(0), n, [&](size_t j) {
      if (row[j] == 0) return;
      Element& e = mesh.elements[leaves[j]];
      Color d = e.reflectance * shot * (row[j] * shooterArea / e.area);
      e.radiosity += d;
      unshot[j] += d;
    });
    remaining = 0;
    for (size_t i = 0; i < n; ++i) remaining += norm1(unshot[i]) * mesh.elements[leaves[i]].area;
    // Progress in thousandths of the way, on a log scale, from all unshot to the tolerance.
    if (ctx && total > 0 && remaining > 0) {
      double done = std::log(remaining / total) / std::log(double(options.tolerance));
      int64_t units = int64_t(1000 * std::clamp(done, 0.0, 1.0));
      if (units > reported) ctx->advance(units - reported), reported = units;
    }
  }
  stats.residual = total > 0 ? remaining / total : 0;
  // The ambient term (Cohen et al. 1988): the unshot radiosity, spread as if it were
  // uniform over the scene and reflected an infinite number of times with the mean
  // reflectance, R = 1 / (1 - rho_mean), added on display.
  if (area > 0) {
    Color rhoMean = rhoArea / float(area);
    Color unshotMean(0.f);
    for (size_t i = 0; i < n; ++i) unshotMean += unshot[i] * (mesh.elements[leaves[i]].area / float(area));
    Color ambient(unshotMean.x / std::max(1e-6f, 1 - rhoMean.x),
                  unshotMean.y / std::max(1e-6f, 1 - rhoMean.y),
                  unshotMean.z / std::max(1e-6f, 1 - rhoMean.z));
    for (size_t i = 0; i < n; ++i) {
      Element& e = mesh.elements[leaves[i]];
      e.radiosity += e.reflectance * ambient;
    }
  }
  return stats;
}

// Hanrahan, Salzman and Aupperle's hierarchical radiosity over the element trees.
class Hierarchy {
 public:
  Hierarchy(const Scene& scene, Mesh& mesh, const SolveOptions& options, const Visibility& vis,
            PassContext* ctx)
      : scene_(scene), mesh_(mesh), options_(options), vis_(vis), ctx_(ctx) {
    float largest = 0;
    for (const Element& e : mesh.elements)
      largest = std::max({largest, mesh.edgeLength(e, 0), mesh.edgeLength(e, 1)});
    minSize_ = options.minElementSize > 0 ? options.minElementSize : largest / 64;
  }

  SolveStats run() {
    SolveStats stats;
    auto t0 = Clock::now();
    // Every pair of patches that can exchange light starts with one link each way, refined
    // at once where the emitters make F B large.
    std::vector<uint32_t> roots;
    for (const Patch& p : mesh_.patches) roots.push_back(p.root);
    updateDirect(stats);
    initialise(mesh_, mesh_.leaves());
    pullAll(mesh_);
    for (uint32_t p : roots)
      for (uint32_t q : roots)
        if (p != q) refine(p, q);
    stats.formFactorSeconds += since(t0);
    if (ctx_) ctx_->setTotal(options_.refinements + 1);  // progress: one unit a round
    for (int round = 0; round <= options_.refinements; ++round) {
      if (cancelled(ctx_)) return stats;
      if (ctx_ && round > 0) ctx_->advance();
      if (round > 0) {
        auto t1 = Clock::now();
        if (!refineLinks()) break;  // nothing refined: the solution stands
        stats.formFactorSeconds += since(t1);
      }
      updateDirect(stats);
      auto t2 = Clock::now();
      double before = stats.formFactorSeconds;
      iterate(stats);
      stats.solveSeconds += since(t2) - (stats.formFactorSeconds - before);
    }
    stats.links = 0;
    for (const auto& l : links_) stats.links += l.size();
    return stats;
  }

 private:
  struct Link {
    uint32_t source;
    float F;
  };

  bool canSplit(uint32_t e) const {
    const Element& n = mesh_.elements[e];
    return n.depth < 40 && 0.5f * std::max(mesh_.edgeLength(n, 0), mesh_.edgeLength(n, 1)) >= minSize_;
  }
  uint32_t children(uint32_t e) {
    if (mesh_.elements[e].leaf()) {
      uint32_t first = mesh_.split(e);
      // Fresh leaves: reflectance at their own centre (textures), direct light to come.
      for (uint32_t c = first; c < first + 2; ++c) {
        Element& n = mesh_.elements[c];  // the parent's direct light until updateDirect()
        n.reflectance = reflectanceAt(scene_, mesh_.patches[n.patch], n.centre);
      }
      fresh_.push_back(first);
      fresh_.push_back(first + 1);
    }
    return uint32_t(mesh_.elements[e].child);
  }
  float brightness(uint32_t e) const { return maxComponent(mesh_.elements[e].radiosity); }

  // The error a link p <- q may carry into B_p, the BF criterion: the light it moves,
  // rho_p B_q F_pq, times how far the kernel can vary over the pair. F_pq grows with q's
  // size and F_qp with p's, so max(F_pq, F_qp) bounds both, and its larger term names the
  // element to split. Returns the error; splitSource tells which side to split.
  float linkError(uint32_t p, uint32_t q, bool& splitSource) const {
    const Element &ep = mesh_.elements[p], &eq = mesh_.elements[q];
    float fpq = formFactorEstimate(mesh_, ep, eq), fqp = formFactorEstimate(mesh_, eq, ep);
    splitSource = fpq >= fqp;
    return maxComponent(ep.reflectance) * brightness(q) * std::max(fpq, fqp);
  }

  // Links p (receiver) to q (source) when the link's error is below the threshold (or
  // neither element may be split further); else splits the element the error names (or
  // the other, when that one cannot split) and recurses.
  void refine(uint32_t p0, uint32_t q0) {
    std::vector<std::pair<uint32_t, uint32_t>> stack{{p0, q0}};
    for (uint64_t step = 0; !stack.empty(); ++step) {
      if ((step & 4095) == 0 && cancelled(ctx_)) return;
      auto [p, q] = stack.back();
      stack.pop_back();
      if (!facing(mesh_, mesh_.elements[p], mesh_.elements[q])) continue;
      bool splitSource = false;
      float error = linkError(p, q, splitSource);
      bool splitP = canSplit(p), splitQ = canSplit(q);
      if (error <= threshold_ || (!splitP && !splitQ)) {
        addLink(p, q);
        continue;
      }
      if (splitQ && (!splitP || splitSource)) {
        uint32_t c = children(q);
        stack.push_back({p, c});
        stack.push_back({p, c + 1});
      } else {
        uint32_t c = children(p);
        stack.push_back({c, q});
        stack.push_back({c + 1, q});
      }
    }
  }

  void addLink(uint32_t p, uint32_t q) { pending_.push_back({p, q}); }

  // Form factors of the links found since the last call, in parallel.
  void resolvePending() {
    links_.resize(mesh_.elements.size());
    std::vector<float> F(pending_.size());
    tbb::parallel_for(size_t(0), pending_.size(), [&](size_t k) {
      F[k] = formFactor(mesh_, pending_[k].first, pending_[k].second, options_.rays, options_.seed, vis_);
    });
    // Links whose samples all missed (F = 0) are kept: a coarse pair that is only partly
    // visible may miss with few rays, and refineLinks() must see it again to split it
    // (dropped, it lost its light for good: the Cornell box's tall block was 55% dark at 4
    // rays a link). They carry nothing while they stay coarse.
    for (size_t k = 0; k < pending_.size(); ++k)
      links_[pending_[k].first].push_back({pending_[k].second, F[k]});
    pending_.clear();
  }

  // Re-examines every link with the current radiosities; true when any was refined.
  bool refineLinks() {
    updateThreshold();
    bool any = false;
    const size_t count = links_.size();
    for (size_t p = 0; p < count; ++p) {
      // Refined links become pending ones (resolved below, after every receiver); the
      // others stay.
      std::vector<Link> old = std::move(links_[p]);
      links_[p].clear();
      for (const Link& l : old) {
        bool splitSource = false;
        if (linkError(uint32_t(p), l.source, splitSource) > threshold_ &&
            (canSplit(uint32_t(p)) || canSplit(l.source))) {
          refine(uint32_t(p), l.source);
          any = true;
        } else {
          links_[p].push_back(l);
        }
      }
    }
    resolvePending();
    return any;
  }

  // The threshold is relative to the scene's mean radiosity (area-weighted, emitters
  // included): relative to the brightest element (the lights), the transfers between walls
  // would never refine, and their piecewise-constant error stays (the ceiling of the Cornell
  // box came out 16% dark).
  void updateThreshold() {
    double sum = 0, area = 0;
    for (const Patch& p : mesh_.patches) {
      const Element& e = mesh_.elements[p.root];
      sum += double(maxComponent(e.radiosity)) * e.area;
      area += e.area;
    }
    threshold_ = float(options_.linkTolerance * (area > 0 ? sum / area : 0));
  }

  // H of the leaves created since the last call (their parents' value until then).
  void updateDirect(SolveStats& stats) {
    if (!directDone_) {
      stats.directRays += computeDirect(scene_, mesh_, mesh_.leaves(), options_.directSamples);
      directDone_ = true;
      fresh_.clear();
      updateThreshold();
      return;
    }
    std::vector<uint32_t> leaves;
    for (uint32_t e : fresh_)
      if (mesh_.elements[e].leaf()) leaves.push_back(e);
    fresh_.clear();
    stats.directRays += computeDirect(scene_, mesh_, leaves, options_.directSamples);
  }

  // Jacobi iterations of gather (each element's irradiance from its links) and push-pull
  // (irradiance pushed down to the leaves, B = E + rho (H + gathered) there, and pulled
  // back up as area-weighted means) until B changes by less than the tolerance.
  void iterate(SolveStats& stats) {
    if (!pending_.empty()) {
      auto t0 = Clock::now();
      resolvePending();
      stats.formFactorSeconds += since(t0);
    }
    links_.resize(mesh_.elements.size());
    const int iterations = options_.maxIterations > 0 ? options_.maxIterations : 1000;
    for (int k = 0; k < iterations; ++k) {
      if (cancelled(ctx_)) return;
      tbb::parallel_for(size_t(0), links_.size(), [&](size_t p) {
        Color sum(0.f);
        for (const Link& l : links_[p]) sum += mesh_.elements[l.source].radiosity * l.F;
        mesh_.elements[p].gathered = sum;
      });
      double change = 0, total = 0;
      std::vector<double> changes(mesh_.patches.size()), totals(mesh_.patches.size());
      tbb::parallel_for(size_t(0), mesh_.patches.size(),
                        [&](size_t i) { push(mesh_.patches[i].root, Color(0.f), changes[i], totals[i]); });
      for (size_t i = 0; i < changes.size(); ++i) change += changes[i], total += totals[i];
      pullAll(mesh_);
      ++stats.iterations;
      stats.residual = total > 0 ? change / total : 0;
      if (stats.residual < options_.tolerance) {
        stats.converged = true;
        return;
      }
    }
  }

  void push(uint32_t e, Color down, double& change, double& total) {
    Element& n = mesh_.elements[e];
    Color irradiance = down + n.gathered;
    if (n.leaf()) {
      Color b = n.emission + n.reflectance * (n.direct + irradiance);
      change += norm1(b - n.radiosity);
      total += norm1(b);
      n.radiosity = b;
      return;
    }
    uint32_t c = uint32_t(n.child);
    push(c, irradiance, change, total);
    push(c + 1, irradiance, change, total);
  }

  const Scene& scene_;
  Mesh& mesh_;
  const SolveOptions& options_;
  const Visibility& vis_;
  PassContext* ctx_;
  float minSize_ = 0, threshold_ = 0;
  bool directDone_ = false;
  std::vector<std::vector<Link>> links_;  // by receiving element
  std::vector<std::pair<uint32_t, uint32_t>> pending_;
  std::vector<uint32_t> fresh_;
};

}  // namespace

uint64_t computeDirect(const Scene& scene, Mesh& mesh, const std::vector<uint32_t>& elements, int samples) {
  std::vector<const Light*> lights;
  for (const auto& l : scene.lights)
    if (!l->isArea() && !l->isAmbient()) lights.push_back(l.get());
  if (lights.empty()) return 0;
  const int m = std::max(1, int(std::ceil(std::sqrt(double(std::max(1, samples))))));
  std::atomic<uint64_t> rays{0};
  tbb::parallel_for(size_t(0), elements.size(), [&](size_t k) {
    Element& e = mesh.elements[elements[k]];
    const Vec3f n = mesh.patches[e.patch].normal;
    RayCounters counters;
    SampleStream stream(scene.film.seed ^ 0x7261646fULL, elements[k], 0);
    Color sum(0.f);
    for (int sample = 0; sample < m * m; ++sample) {
      ElementPoint x = pointOn(mesh, e, (float(sample % m) + stream.next1D()) / m,
                               (float(sample / m) + stream.next1D()) / m);
      Vec3f error(gamma(16) * maxComponent(abs(x.p)));
      for (size_t li = 0; li < lights.size(); ++li) {
        LightSample ls;
        if (!lights[li]->sample(x.p, stream, ls)) continue;
        float c = dot(n, ls.wi);
        if (c <= 0) continue;
        float v = 1;
        if (lights[li]->shadows) v = shadowTransmittance(scene, x.p, error, n, ls, counters);
        sum += ls.value * (c * v * x.weight);
      }
    }
    e.direct = sum / float(m * m);
    rays.fetch_add(counters.shadow, std::memory_order_relaxed);
  });
  return rays.load();
}

double residual(const Mesh& mesh, const std::vector<uint32_t>& leaves, const std::vector<float>& F) {
  const size_t n = leaves.size();
  std::vector<double> r(n), b(n);
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    Color sum(0.f);
    const float* row = &F[i * n];
    for (size_t j = 0; j < n; ++j)
      if (row[j] != 0) sum += mesh.elements[leaves[j]].radiosity * row[j];
    const Element& e = mesh.elements[leaves[i]];
    r[i] = norm1(e.radiosity - e.emission - e.reflectance * (e.direct + sum));
    b[i] = norm1(e.radiosity);
  });
  double rs = 0, bs = 0;
  for (size_t i = 0; i < n; ++i) rs += r[i], bs += b[i];
  return bs > 0 ? rs / bs : 0;
}

std::vector<float> formFactorMatrix(const Mesh& mesh, const std::vector<uint32_t>& leaves,
                                    const SolveOptions& options, const Visibility& vis, PassContext* ctx) {
  const size_t n = leaves.size();
  std::vector<float> F(n * n, 0.0f);
  RowSource rows(mesh, leaves, options, vis);
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    if (cancelled(ctx)) return;
    rows.row(i, &F[i * n]);
    if (ctx) ctx->advance();
  });
  return F;
}

SolveStats solve(const Scene& scene, Mesh& mesh, const SolveOptions& options, PassContext* ctx) {
  SceneVisibility vis(scene);
  SolveStats stats;
  if (options.solver == "hierarchical") {
    stats = Hierarchy(scene, mesh, options, vis, ctx).run();
  } else {
    std::vector<uint32_t> leaves = mesh.leaves();
    auto t0 = Clock::now();
    stats.directRays = computeDirect(scene, mesh, leaves, options.directSamples);
    if (options.solver == "gauss_seidel") {
      if (ctx) ctx->setTotal(int64_t(leaves.size()));
      std::vector<float> F = formFactorMatrix(mesh, leaves, options, vis, ctx);
      const double formFactorSeconds = since(t0);
      auto t1 = Clock::now();
      uint64_t direct = stats.directRays;
      stats = gaussSeidel(mesh, leaves, F, options, ctx);
      stats.directRays = direct;
      stats.formFactorSeconds = formFactorSeconds;
      stats.solveSeconds = since(t1);
    } else {
      RowSource rows(mesh, leaves, options, vis);
      double ffSeconds = 0;
      uint64_t direct = stats.directRays;
      stats = progressive(mesh, leaves, rows, options, ctx, ffSeconds);
      stats.directRays = direct;
      stats.formFactorSeconds = ffSeconds;
      stats.solveSeconds = since(t0) - ffSeconds;
    }
  }
  pullAll(mesh);
  stats.formFactorRays = vis.rays();
  return stats;
}

}  // namespace lancer::radiosity
