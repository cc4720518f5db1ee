// "attribute": a value the hit shape carries per primitive, as a texture: a hair strand's
// own colour (the `.hair` format's colour array, a groom's colour variation), so that any
// colour or scalar input of a material can follow it.
//
//   "textures": {"strand": {"type": "attribute", "name": "color", "default": [0.4, 0.25, 0.1]}}
//   "materials": {"fur": {"type": "kajiya_kay", "kd": {"texture": "strand"}, ...}}
//
// Keys:
//   name     the attribute (Shape::attribute): "color" for hair strands.
//   default  the value where the shape has no such attribute (default 0.5 grey).
//   max      the largest value it hands out (default 1): attributes are clamped to
//            [0, max], so that a reflectance read from a file stays a reflectance.
#include <algorithm>

#include "core/geometry/shape.h"
#include "core/params/params.h"
#include "core/plugin/registry.h"
#include "core/textures/texture.h"

namespace lancer {

namespace {

class AttributeTexture final : public Texture {
 public:
  explicit AttributeTexture(const Params& p) {
    name_ = p.string("name");
    if (name_.empty()) p.fail("name", "must not be empty");
    max_ = float(p.positive("max", 1.0));
    fallback_ = clamped(p.color("default", Color(0.5f)));
  }

  Color evaluate(const TextureQuery& q) const override {
    Color value;
    if (q.shape && q.shape->attribute(name_, q.primId, q.uv, value)) return clamped(value);
    return fallback_;
  }

  Color maxValue() const override { return Color(max_); }

 private:
  Color clamped(const Color& c) const {
    return {std::clamp(c.x, 0.0f, max_), std::clamp(c.y, 0.0f, max_), std::clamp(c.z, 0.0f, max_)};
  }
  std::string name_;
  float max_ = 1;
  Color fallback_;
};

}  // namespace

LANCER_REGISTER_TYPE(Texture, "attribute", [](const Params& p, BuildContext&) -> std::unique_ptr<Texture> {
  return std::make_unique<AttributeTexture>(p);
});

}  // namespace lancer
