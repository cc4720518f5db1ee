#include "core/textures/texture.h"

#include "core/plugin/build_context.h"

namespace lancer {

float Texture::evaluateScalar(const TextureQuery& query) const {
  Color c = evaluate(query);
  return (c.x + c.y + c.z) * (1.0f / 3.0f);
}

namespace {

// When params[key] is {"texture": NAME}: the texture, with its name in `name`; else null.
const Texture* textureReference(const Params& params, const std::string& key, BuildContext& context,
                                std::string& name) {
  auto reference = params.textureReference(key);
  if (!reference) return nullptr;
  name = *reference;
  return context.texture(params, key, name);
}

}  // namespace

ColorInput readColorInput(const Params& params, const std::string& key, const Color& fallback,
                          BuildContext& context) {
  ColorInput input;
  input.texture = textureReference(params, key, context, input.textureName);
  if (!input.texture) input.value = params.color(key, fallback);
  return input;
}

ScalarInput readScalarInput(const Params& params, const std::string& key, double fallback, bool positive,
                            BuildContext& context) {
  ScalarInput input;
  input.texture = textureReference(params, key, context, input.textureName);
  if (!input.texture)
    input.value = float(positive ? params.positive(key, fallback) : params.nonNegative(key, fallback));
  return input;
}

}  // namespace lancer
