// A test plugin for passes and declared effects, outside plugins/ to prove that neither
// needs a core edit. Not part of the scene contract.
//
//   "passes": [{"type": "test_busy", "name": "busy", "units": 200, "unit_ms": 5,
//               "value": [0.2, 0.4, 0.6], "cacheable": true}],
//   "integrator": {"type": "test_pass_colour", "pass": "busy"}
//
// test_busy: `units` units of work of about `unit_ms` milliseconds each (a hash chain,
// real work rather than a sleep, so that the pass occupies its thread), progress after
// each unit and a cancel check as often; its result is `value` and the hash chain's end
// (so that a result read from the cache is seen to be the same). Cacheable unless
// "cacheable": false; the key is the core's content key (core/passes/pass_cache.h).
//
// test_pass_colour: every camera ray that hits something returns the named pass's
// value (black when it misses). It handles only "emission" and "test_pass_colour_fill"
// (an effect no core code knows): under it a glass sphere's refraction, a light's
// shadow rays and a medium are reported as not simulated, with the reason.
#include <chrono>
#include <istream>
#include <ostream>

#include "core/effects/effects.h"
#include "core/error.h"
#include "core/integrators/integrator.h"
#include "core/integrators/visibility.h"
#include "core/passes/pass_cache.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"

LANCER_PLUGIN()

namespace {

using namespace lancer;

struct BusyResult final : PassResult {
  Color value;
  uint64_t chain = 0;
  void write(std::ostream& out) const override {
    out << value.x << ' ' << value.y << ' ' << value.z << ' ' << chain;
  }
};

class BusyPass final : public Pass {
 public:
  explicit BusyPass(const Params& p)
      : units_(p.integer("units", 100, 1)),
        unitMs_(p.nonNegative("unit_ms", 1.0)),
        value_(p.color("value", Color(0.5f))),
        cacheable_(p.boolean("cacheable", true)) {}

  std::unique_ptr<PassResult> run(const Scene&, PassContext& ctx) const override {
    auto result = std::make_unique<BusyResult>();
    result->value = value_;
    ctx.setTotal(units_);
    uint64_t h = 0x9e3779b97f4a7c15ULL;
    for (int u = 0; u < units_; ++u) {
      auto end = std::chrono::steady_clock::now() + std::chrono::microseconds(int64_t(unitMs_ * 1000));
      do {
        for (int k = 0; k < 1000; ++k) h = (h ^ (h >> 31)) * 0xbf58476d1ce4e5b9ULL + uint64_t(k);
        if (ctx.cancelled()) return result;
      } while (std::chrono::steady_clock::now() < end);
      ctx.advance();
    }
    result->chain = h;
    return result;
  }
  bool cacheable() const override { return cacheable_; }
  std::string cacheKey(const Scene& scene) const override { return contentKey(scene, *this); }
  std::unique_ptr<PassResult> readResult(std::istream& in) const override {
    auto result = std::make_unique<BusyResult>();
    in >> result->value.x >> result->value.y >> result->value.z >> result->chain;
    if (!in) return nullptr;
    return result;
  }

 private:
  int units_;
  double unitMs_;
  Color value_;
  bool cacheable_;
};

class PassColourIntegrator final : public Integrator {
 public:
  explicit PassColourIntegrator(const Params& p) : pass_(p.string("pass")) { readCommon(p); }

  void declareEffects(EffectsBuilder& b, const Scene&) const override {
    b.handle("emission");
    b.request("test_pass_colour_fill", "every hit shows the value of pass '" + pass_ + "'");
    b.handle("test_pass_colour_fill");
  }
  void prepare(const Scene& scene) override {
    const BusyResult* r = scene.passResults.find<BusyResult>(pass_);
    if (!r) throw Error(scene.name + ": integrator.pass: no pass named '" + pass_ + "' ran");
    value_ = r->value;
  }
  bool takesTracedCameraRays() const override { return true; }
  CameraSample trace(const Scene& scene, const CameraRay& camera, SampleStream&,
                     RayCounters& counters) const override {
    CameraSample out;
    Ray ray;
    RayHit rh;
    if (!firstCameraHit(scene, camera, counters, ray, rh)) return out;
    out.alpha = 1;
    out.radiance = value_;
    return out;
  }

 private:
  std::string pass_;
  Color value_;
};

}  // namespace

LANCER_REGISTER_TYPE(Pass, "test_busy", [](const Params& p, BuildContext&) -> std::unique_ptr<Pass> {
  return std::make_unique<BusyPass>(p);
});
LANCER_REGISTER_TYPE(Integrator, "test_pass_colour",
                     [](const Params& p, BuildContext&) -> std::unique_ptr<Integrator> {
                       return std::make_unique<PassColourIntegrator>(p);
                     });
