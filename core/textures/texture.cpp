#include "core/textures/texture.h"

namespace lancer {

float Texture::evaluateScalar(const TextureQuery& query) const {
  Color c = evaluate(query);
  return (c.x + c.y + c.z) * (1.0f / 3.0f);
}

}  // namespace lancer
