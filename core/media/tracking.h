// The estimators that walk a medium's majorant segments (core/media/medium.h): delta
// tracking for the path's free flights, residual ratio tracking for transmittance.
//
// Free flights (spectral tracking, Kutz et al. 2017, the form of delta tracking for RGB):
// tentative collisions are drawn segment by segment with the scalar rate
// mu = max_c sigma_maj,c (t += -ln(1 - u) / mu), so that T_maj(t) mu / pdf(t) = 1. At a
// tentative collision x the radiative transfer equation reads
//   L(x) = (sigma_a Le + sigma_s L_s + sigma_n L_next) / mu,   sigma_n = mu - sigma_t >= 0
// per channel (L_s the in-scattered radiance, L_next the flight continued). Estimated as:
//   - emission by the collision estimator: L += beta sigma_a Le / mu at every tentative
//     collision, before choosing the event;
//   - then scatter with probability P_s = w_s / (w_s + w_n), else continue (a null
//     collision) with P_n = w_n / (w_s + w_n), where w_s = mean_c(beta sigma_s) and
//     w_n = mean_c(beta sigma_n) (the throughput-weighted, "history-aware" choice), and
//     beta *= sigma_s / (mu P_s) or sigma_n / (mu P_n). Absorption has no event of its
//     own: its only contribution, the emission, is already counted.
// For a grey medium sigma_n = 0 (mu = sigma_t): every collision scatters, with beta
// multiplied by the albedo sigma_s / sigma_t, as Mitsuba's volpath weights it. A medium
// that does not scatter or emit skips collisions altogether: beta *= T (residual ratio
// tracking), an estimator without the binary noise of "survive with probability T".
//
// Transmittance (residual ratio tracking, Novak et al. 2014), per segment:
//   T *= exp(-sigma_c (t1 - t0)) prod_i (1 - (sigma_t(x_i) - sigma_c) / mu_r),
// x_i drawn with mu_r = max_c (sigma_maj - sigma_c); once T falls below 0.05 (largest
// channel) a Russian roulette keeps it with probability 0.25 (and divides by it). With
// sigma_c = 0 it is plain ratio tracking; with sigma_c = sigma_t (homogeneous) it is exact.
//
// Both stop after kMaxCollisions tentative collisions in one call (a path through an
// unbounded medium with a channel of zero extinction would otherwise never end): the path
// or shadow ray then counts as absorbed.
#pragma once
#include "core/media/medium.h"
#include "core/sampling/sample_stream.h"

namespace lancer {

constexpr int kMaxCollisions = 1 << 16;

struct MediumScattering {
  Vec3f p;
  float t = 0;
  MediumProperties props;
};

// One free flight from origin along direction (unit) to at most tMax. Multiplies beta by
// the tracking weights and adds the medium's emission (times beta) to radiance. Returns
// true for a real scattering event (in `out`); false when the flight reached tMax (beta
// may have become 0: absorbed).
bool sampleFreeFlight(const Medium& medium, const Vec3f& origin, const Vec3f& direction, float tMax,
                      SampleStream& samples, Color& beta, Color& radiance, MediumScattering& out);

// An unbiased estimate of exp(-int_0^tMax sigma_t) per channel (residual ratio tracking).
Color transmittance(const Medium& medium, const Vec3f& origin, const Vec3f& direction, float tMax,
                    SampleStream& samples);

}  // namespace lancer
