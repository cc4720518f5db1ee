// "checker": two colours alternating in squares.
//
//   {"type": "checker", "color1": [0.9,0.9,0.9], "color2": [0.1,0.1,0.1],
//    "scale": 8, "space": "uv"}
//
// space "uv" (default): scale x scale squares over the unit (u,v) square, so a quad
//   shows exactly scale squares along each edge.
// space "object" or "world": a solid 3D checker of cubes of side 1/scale, in the
//   object's own coordinates (it follows the object) or in world coordinates.
// color1 covers the square containing the origin (u = v = 0, or the point 0,0,0).
#include <cmath>

#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "core/textures/texture.h"

namespace lancer {

namespace {

class CheckerTexture final : public Texture {
 public:
  explicit CheckerTexture(const Params& p) {
    color1_ = p.color("color1", Color(0.9f));
    color2_ = p.color("color2", Color(0.1f));
    scale_ = float(p.positive("scale", 8.0));
    std::string space = p.choice("space", {"uv", "object", "world"}, "uv");
    space_ = space == "uv" ? Space::Uv : (space == "object" ? Space::Object : Space::World);
  }

  Color evaluate(const TextureQuery& q) const override {
    long parity;
    if (space_ == Space::Uv) {
      parity = long(std::floor(q.uv.x * scale_)) + long(std::floor(q.uv.y * scale_));
    } else {
      const Vec3f& p = space_ == Space::Object ? q.objectP : q.p;
      parity =
          long(std::floor(p.x * scale_)) + long(std::floor(p.y * scale_)) + long(std::floor(p.z * scale_));
    }
    return (parity & 1) ? color2_ : color1_;
  }

  Color maxValue() const override { return max(color1_, color2_); }

 private:
  enum class Space { Uv, Object, World };
  Color color1_, color2_;
  float scale_ = 8;
  Space space_ = Space::Uv;
};

}  // namespace

LANCER_REGISTER_TYPE(Texture, "checker", [](const Params& p, BuildContext&) -> std::unique_ptr<Texture> {
  return std::make_unique<CheckerTexture>(p);
});

}  // namespace lancer
