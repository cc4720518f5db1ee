#include "core/scene/build_context.h"

#include "core/error.h"
#include "core/textures/texture.h"

namespace lancer {

std::filesystem::path BuildContext::resolveFile(const Params& params, const std::string& key) const {
  std::string name = params.string(key);
  std::filesystem::path path = name;
  if (path.is_relative()) path = baseDir_ / path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    // Named as the user would type it: relative to the working directory when it lies
    // below it (so "scene.json: objects[0].file: file not found: meshes/bunny.obj"),
    // otherwise absolute.
    std::filesystem::path shown = path.lexically_normal();
    std::filesystem::path cwd = std::filesystem::current_path(ec);
    if (!ec && shown.is_absolute()) {
      std::filesystem::path rel = shown.lexically_relative(cwd);
      if (!rel.empty() && *rel.begin() != "..") shown = rel;
    }
    params.fail(key, "file not found: " + shown.string());
  }
  return path;
}

const Texture* BuildContext::texture(const Params& params, const std::string& key,
                                     const std::string& name) const {
  auto it = textures_.find(name);
  if (it == textures_.end()) params.fail(key, "unknown texture '" + name + "'");
  return it->second;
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
