#include "core/media/tracking.h"

#include <cmath>

#include "core/materials/material.h"  // channelMean

namespace lancer {

namespace {

// The distance to the next tentative collision at rate mu: -ln(1 - u) / mu, u in [0, 1).
inline float exponentialStep(float u, float mu) {
  return -std::log1p(-u) / mu;
}

}  // namespace

Color transmittance(const Medium& medium, const Vec3f& origin, const Vec3f& direction, float tMax,
                    SampleStream& samples) {
  Color T(1.f);
  int collisions = 0;
  forEachMajorant(medium, origin, direction, tMax, [&](const MajorantSegment& s) {
    // The control's part in closed form: exp(-sigma_c (t1 - t0)); 0 * infinity is 0 here.
    float length = s.t1 - s.t0;
    for (int c = 0; c < 3; ++c)
      if (s.sigmaControl[c] > 0) T[c] *= std::exp(-s.sigmaControl[c] * length);
    float mu = maxComponent(s.sigmaMajorant - s.sigmaControl);
    if (mu > 0) {
      for (float t = s.t0;;) {
        t += exponentialStep(samples.next1D(), mu);
        if (!(t < s.t1)) break;
        if (++collisions > kMaxCollisions) {
          T = Color(0.f);
          return false;
        }
        MediumProperties mp = s.uniform ? *s.uniform : medium.at(origin + direction * t);
        Color residual = mp.sigmaA + mp.sigmaS - s.sigmaControl;
        T *= Color(1.f) - residual / mu;
        if (maxComponent(T) < 0.05f) {  // Russian roulette: unbiased, bounds the work
          if (samples.next1D() >= 0.25f) {
            T = Color(0.f);
            return false;
          }
          T = T / 0.25f;
        }
      }
    }
    return !isBlack(T);
  });
  return T;
}

bool sampleFreeFlight(const Medium& medium, const Vec3f& origin, const Vec3f& direction, float tMax,
                      SampleStream& samples, Color& beta, Color& radiance, MediumScattering& out) {
  const bool emits = medium.emits();
  if (!medium.scatters() && !emits) {
    beta *= transmittance(medium, origin, direction, tMax, samples);
    return false;
  }
  bool scattered = false;
  int collisions = 0;
  forEachMajorant(medium, origin, direction, tMax, [&](const MajorantSegment& s) {
    float mu = maxComponent(s.sigmaMajorant);
    if (!(mu > 0)) return true;  // nothing to collide with here
    for (float t = s.t0;;) {
      t += exponentialStep(samples.next1D(), mu);
      if (!(t < s.t1)) return true;  // on to the next segment
      if (++collisions > kMaxCollisions) {
        beta = Color(0.f);
        return false;
      }
      Vec3f p = origin + direction * t;
      MediumProperties mp = s.uniform ? *s.uniform : medium.at(p);
      if (emits) radiance += beta * mp.sigmaA * mp.emission / mu;
      Color sigmaN = max(Color(mu) - mp.sigmaA - mp.sigmaS, Color(0.f));
      float ws = channelMean(beta * mp.sigmaS), wn = channelMean(beta * sigmaN);
      if (!(ws + wn > 0)) {  // only absorption is left
        beta = Color(0.f);
        return false;
      }
      if (samples.next1D() * (ws + wn) < ws) {
        beta *= mp.sigmaS * ((ws + wn) / (mu * ws));
        out.p = p;
        out.t = t;
        out.props = mp;
        scattered = true;
        return false;
      }
      beta *= sigmaN * ((ws + wn) / (mu * wn));
    }
  });
  return scattered;
}

}  // namespace lancer
