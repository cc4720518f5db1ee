// Textures: functions of the shading point that give a colour. Any colour or scalar
// material parameter may be a texture ({"texture": NAME}); ColorInput holds either.
#pragma once
#include <string>

#include "core/math/vec.h"

namespace lancer {

class Params;
class BuildContext;

struct TextureQuery {
  Vec3f p;        // world space
  Vec3f objectP;  // object space: solid textures follow the object
  Vec2f uv;
};

class Texture {
 public:
  virtual ~Texture() = default;
  virtual Color evaluate(const TextureQuery& query) const = 0;
  // An upper bound of evaluate() per channel (energy checks of materials).
  virtual Color maxValue() const = 0;
};

struct ColorInput {
  Color value;
  const Texture* texture = nullptr;
  std::string textureName;

  Color eval(const TextureQuery& q) const { return texture ? texture->evaluate(q) : value; }
  Color upperBound() const { return texture ? texture->maxValue() : value; }
  bool isZero() const { return !texture && isBlack(value); }
};

// Reads key as a colour (number or triple) or as {"texture": NAME} from the scene's textures.
ColorInput readColorInput(const Params& params, const std::string& key, const Color& fallback,
                          BuildContext& context);

}  // namespace lancer
