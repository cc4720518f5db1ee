// The minimal test plugin: one texture type, "test_gradient" (colour = (u, v, 0)),
// built outside plugins/ to prove that a new plugin needs no core edit. Built a second
// time with LANCER_TEST_WRONG_ABI to prove that the loader refuses a mismatched ABI.
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/textures/texture.h"

#ifdef LANCER_TEST_WRONG_ABI
extern "C" __attribute__((visibility("default"))) int lancer_plugin_abi_version() {
  return lancer::kPluginAbiVersion + 1000;
}
#define LANCER_TEST_TYPE "test_bad_abi"
#else
LANCER_PLUGIN()
#define LANCER_TEST_TYPE "test_gradient"
#endif

namespace {

class GradientTexture final : public lancer::Texture {
 public:
  explicit GradientTexture(const lancer::Params& p) : gain_(float(p.positive("gain", 1.0))) {}
  lancer::Color evaluate(const lancer::TextureQuery& q) const override {
    return lancer::Color(q.uv.x * gain_, q.uv.y * gain_, 0.0f);
  }
  lancer::Color maxValue() const override { return lancer::Color(gain_, gain_, 0.0f); }

 private:
  float gain_;
};

}  // namespace

LANCER_REGISTER_TYPE(Texture, LANCER_TEST_TYPE,
                     [](const lancer::Params& p, lancer::BuildContext&) -> std::unique_ptr<lancer::Texture> {
                       return std::make_unique<GradientTexture>(p);
                     });
