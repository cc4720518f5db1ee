// The radiosity equation (seed 3.5.1), per element i and colour channel,
//   B_i = E_i + rho_i (H_i + Sum_j F_ij B_j),
// where H_i is the irradiance from the lights that are not surfaces (point, spot,
// directional, environment: sampled with shadow rays) and F_ij the form factor from i to j.
// Three solvers:
//   - Gauss-Seidel (the seed's): the full matrix F, rows by the hemicube or by ray casting,
//     swept in place until the residual ||B - E - rho (H + F B)||_1 / ||B||_1 < tolerance;
//   - progressive refinement (Cohen, Chen, Wallace and Greenberg 1988): the element with the
//     most unshot power shoots it, dB_j += rho_j F_ji dB_i = rho_j F_ij (A_i / A_j) dB_i, one
//     row at a time and no matrix; the result adds the ambient term for what is still unshot;
//   - hierarchical (Hanrahan, Salzman and Aupperle 1991): links between element pairs of
//     any level, refined where F B is large (BF refinement), gathered, then pushed down and
//     pulled up the element trees; rows are never formed, so 10k+ elements stay tractable.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "plugins/radiosity/form_factors.h"
#include "plugins/radiosity/patches.h"

namespace lancer {
struct Scene;
class PassContext;
}  // namespace lancer

namespace lancer::radiosity {

struct SolveOptions {
  std::string solver = "hierarchical";  // gauss_seidel, progressive, hierarchical
  std::string formFactors = "rays";     // rays, hemicube (gauss_seidel, progressive)
  int hemicubeResolution = 128;
  int rays = 16;             // point pairs a form factor (rays), a link (hierarchical)
  int directSamples = 4;     // points an element for H (lights that are not surfaces)
  float tolerance = 0.001f;  // residual (gauss_seidel, hierarchical) or unshot fraction (progressive)
  int maxIterations = 0;  // sweeps, shots or gather iterations; 0: 1000 sweeps or gathers, 10 shots a element
  // hierarchical
  float linkTolerance = 0.001f;  // refine a link while F B_j > linkTolerance mean(B)
  float minElementSize = 0;      // no element edge below this (0: 1/64 of the largest patch edge)
  int refinements = 3;           // rounds of solve then refine
  uint64_t seed = 0;
};

struct SolveStats {
  int iterations = 0;
  double residual = 0;  // the solver's own: see SolveOptions::tolerance
  uint64_t links = 0;   // hierarchical; matrix entries that are not zero otherwise
  uint64_t formFactorRays = 0, directRays = 0;
  double formFactorSeconds = 0, solveSeconds = 0;
  bool converged = false;
};

// Fills `direct` of the given elements from the scene's lights that are not area lights
// (area lights are patches) nor ambient.
uint64_t computeDirect(const Scene& scene, Mesh& mesh, const std::vector<uint32_t>& elements, int samples);

// Solves for the leaves' radiosity (and the internal nodes' as their area-weighted means).
// Returns early, with stats.converged false, when ctx is cancelled.
SolveStats solve(const Scene& scene, Mesh& mesh, const SolveOptions& options, PassContext* ctx);

// ||B - E - rho (H + F B)||_1 / ||B||_1 over the leaves for a given dense F (row-major over
// `leaves`): the check the tests and benchmarks apply to every solver.
double residual(const Mesh& mesh, const std::vector<uint32_t>& leaves, const std::vector<float>& F);

// The dense matrix over the leaves, by the method of options.formFactors.
std::vector<float> formFactorMatrix(const Mesh& mesh, const std::vector<uint32_t>& leaves,
                                    const SolveOptions& options, const Visibility& vis, PassContext* ctx);

}  // namespace lancer::radiosity
