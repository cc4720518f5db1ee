#include "core/media/phase.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/params/params.h"
#include "core/sampling/warps.h"

namespace lancer {

namespace {

// Below this |g| the inversion cancels; the isotropic limit is used (see phase.h).
constexpr float kIsotropicG = 1e-3f;

}  // namespace

float HenyeyGreenstein::density(float cosTheta) const {
  float denom = 1 + g_ * g_ - 2 * g_ * cosTheta;
  return (0.25f * kInvPi) * (1 - g_ * g_) / (denom * std::sqrt(denom));
}

float HenyeyGreenstein::sampleCosTheta(float xi) const {
  if (std::abs(g_) < kIsotropicG) return 1 - 2 * xi;
  float s = (1 - g_ * g_) / (1 - g_ + 2 * g_ * xi);
  return std::clamp((1 + g_ * g_ - s * s) / (2 * g_), -1.0f, 1.0f);
}

bool HenyeyGreenstein::sample(const Vec3f& wo, Vec2f u, PhaseSample& out) const {
  float cosTheta = sampleCosTheta(u.x);
  float sinTheta = std::sqrt(std::max(0.0f, 1 - cosTheta * cosTheta));
  float phi = 2 * kPi * u.y;
  // theta is measured from d = -wo, the direction the arriving ray travelled.
  Frame frame(-wo);
  out.wi = normalize(frame.toWorld({sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta}));
  out.value = out.pdf = density(cosTheta);
  return out.pdf > 0;
}

std::string HenyeyGreenstein::describe() const {
  char buf[48];
  std::snprintf(buf, sizeof buf, "hg g=%g", double(g_));
  return buf;
}

std::unique_ptr<PhaseFunction> readPhaseFunction(const Params& params, const std::string& key) {
  if (!params.has(key)) return std::make_unique<HenyeyGreenstein>(0.0f);
  Params p = params.object(key);
  p.choice("type", {"hg"}, "hg");
  double g = p.number("g", 0.0);
  if (!(g > -1 && g < 1)) p.fail("g", "expected a mean cosine g in (-1, 1), got " + describeJson(p.raw("g")));
  p.finish();
  return std::make_unique<HenyeyGreenstein>(float(g));
}

}  // namespace lancer
