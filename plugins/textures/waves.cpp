// "waves": an analytic height field over (u, v), for bump mapping with exact derivatives.
//
//   {"type": "waves", "amplitude": 0.01, "fu": 4, "fv": 4}
//
//   F(u, v) = amplitude sin(2 pi fu u) sin(2 pi fv v)
//
// evaluateScalar() is F itself, the height in scene units (a material's
// "bump": {"texture": NAME, "scale": 1} displaces by exactly F); scalarDerivatives() gives
// the exact dF/du = 2 pi fu amplitude cos(2 pi fu u) sin(2 pi fv v) and dF/dv likewise, so
// bump mapping takes no finite differences. evaluate() shows the height as a grey in
// [0, 1]: 0.5 + 0.5 F / amplitude. A (u, v) texture, not a solid one: it takes no
// "space" or "scale" (fu, fv are its frequencies).
//   amplitude  the height's amplitude, scene units, > 0 (default 0.01)
//   fu, fv     periods per unit of u and of v, > 0 (default 4, 4)
#include <cmath>

#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/textures/texture.h"

namespace lancer {

namespace {

class WavesTexture final : public Texture {
 public:
  explicit WavesTexture(const Params& p)
      : amplitude_(float(p.positive("amplitude", 0.01))),
        fu_(float(p.positive("fu", 4.0))),
        fv_(float(p.positive("fv", 4.0))) {}

  Color evaluate(const TextureQuery& q) const override {
    return Color(0.5f + 0.5f * evaluateScalar(q) / amplitude_);
  }
  float evaluateScalar(const TextureQuery& q) const override {
    return amplitude_ * std::sin(kTwoPi * fu_ * q.uv.x) * std::sin(kTwoPi * fv_ * q.uv.y);
  }
  bool scalarDerivatives(const TextureQuery& q, float& dFdu, float& dFdv) const override {
    float su = std::sin(kTwoPi * fu_ * q.uv.x), cu = std::cos(kTwoPi * fu_ * q.uv.x);
    float sv = std::sin(kTwoPi * fv_ * q.uv.y), cv = std::cos(kTwoPi * fv_ * q.uv.y);
    dFdu = amplitude_ * kTwoPi * fu_ * cu * sv;
    dFdv = amplitude_ * kTwoPi * fv_ * su * cv;
    return true;
  }
  Color maxValue() const override { return Color(1.f); }

 private:
  static constexpr float kTwoPi = 6.283185307179586f;
  float amplitude_, fu_, fv_;
};

}  // namespace

LANCER_REGISTER_TYPE(Texture, "waves", [](const Params& p, BuildContext&) -> std::unique_ptr<Texture> {
  return std::make_unique<WavesTexture>(p);
});

}  // namespace lancer
