// "homogeneous": a medium with the same coefficients everywhere.
//
//   "media": {"fog": {"type": "homogeneous", "sigma_a": 0.8, "sigma_s": [3.2, 3.2, 3.2],
//                     "phase": {"type": "hg", "g": 0.5}}}
//
// Keys: sigma_a, sigma_s (absorption and scattering coefficients per scene unit, a number
// or RGB, default 0; at least one of them), phase (default {"type": "hg", "g": 0},
// isotropic; see core/media/phase.h), emission (radiance Le, default 0, emitted per unit
// length as sigma_a Le).
//
// Maths: sigma_t = sigma_a + sigma_s, and along a ray T(d) = exp(-sigma_t d) per channel
// (Beer-Lambert). Its majorant is one segment [0, tMax] with sigma_maj = sigma_c = sigma_t:
//   - delta tracking draws collisions with mu = max_c sigma_t,c; for a grey medium every
//     collision is real (sigma_n = 0) and the path is weighted by the albedo sigma_s / sigma_t;
//     a coloured medium has null collisions in its thinner channels;
//   - residual ratio tracking with the control sigma_t has no residual: a shadow ray's
//     transmittance is exp(-sigma_t d) exactly, with no collision and no noise.
#include <cmath>
#include <cstdio>

#include "core/media/medium.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"

namespace lancer {

namespace {

class HomogeneousMedium final : public Medium {
 public:
  explicit HomogeneousMedium(const Params& params) {
    if (!params.has("sigma_a") && !params.has("sigma_s"))
      params.fail("", "expected sigma_a or sigma_s (absorption and scattering per scene unit)");
    props_.sigmaA = params.color("sigma_a", Color(0.f));
    props_.sigmaS = params.color("sigma_s", Color(0.f));
    props_.emission = params.color("emission", Color(0.f));
    sigmaT_ = props_.sigmaA + props_.sigmaS;
    phase_ = readPhaseFunction(params, "phase");
    params.ignore("type");
  }

  void majorants(const Vec3f&, const Vec3f&, float tMax, MajorantVisitor& visitor) const override {
    if (!(tMax > 0)) return;
    MajorantSegment s;
    s.t0 = 0;
    s.t1 = tMax;
    s.sigmaMajorant = s.sigmaControl = sigmaT_;
    visitor.visit(s);
  }
  MediumProperties at(const Vec3f&) const override { return props_; }
  const PhaseFunction& phase() const override { return *phase_; }
  bool scatters() const override { return !isBlack(props_.sigmaS); }
  bool emits() const override { return !isBlack(props_.emission) && !isBlack(props_.sigmaA); }

  std::string describe() const override {
    char buf[160];
    std::snprintf(buf, sizeof buf, "homogeneous (sigma_a %g %g %g, sigma_s %g %g %g, %s)", props_.sigmaA.x,
                  props_.sigmaA.y, props_.sigmaA.z, props_.sigmaS.x, props_.sigmaS.y, props_.sigmaS.z,
                  phase_->describe().c_str());
    return buf;
  }

 private:
  MediumProperties props_;
  Color sigmaT_;
  std::unique_ptr<PhaseFunction> phase_;
};

}  // namespace

LANCER_REGISTER_TYPE(Medium, "homogeneous", [](const Params& p, BuildContext&) -> std::unique_ptr<Medium> {
  return std::make_unique<HomogeneousMedium>(p);
});

}  // namespace lancer
