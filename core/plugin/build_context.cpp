#include "core/plugin/build_context.h"

#include <algorithm>

#include "core/error.h"

namespace lancer {

std::filesystem::path BuildContext::resolveFile(const Params& params, const std::string& key) const {
  std::string name = params.string(key);
  std::filesystem::path path = name;
  if (path.is_relative()) path = baseDir_ / path;
  std::error_code ec;
  std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (!std::filesystem::is_regular_file(status)) {
    // Named as the user would type it: relative to the working directory when it lies
    // below it (so "scene.json: objects[0].file: file not found: meshes/bunny.obj"),
    // otherwise absolute.
    std::filesystem::path shown = path.lexically_normal();
    std::filesystem::path cwd = std::filesystem::current_path(ec);
    if (!ec && shown.is_absolute()) {
      std::filesystem::path rel = shown.lexically_relative(cwd);
      if (!rel.empty() && *rel.begin() != "..") shown = rel;
    }
    // A directory or a device (/dev/zero, a FIFO) is named for what it is: read as a
    // file, a device would never end.
    const char* problem = !std::filesystem::exists(status)        ? "file not found: "
                          : std::filesystem::is_directory(status) ? "is a directory, not a file: "
                                                                  : "not a regular file: ";
    params.fail(key, problem + shown.string());
  }
  // Once each (a factory may resolve its file before reading it through readAsset).
  if (std::find(resolvedFiles_.begin(), resolvedFiles_.end(), path) == resolvedFiles_.end())
    resolvedFiles_.push_back(path);
  return path;
}

void BuildContext::requirePass(const std::string& name, Json spec, const std::string& requiredBy) {
  for (const RequiredPass& p : requiredPasses_)
    if (p.name == name) return;
  requiredPasses_.push_back({name, std::move(spec), requiredBy});
}

const Texture* BuildContext::texture(const Params& params, const std::string& key,
                                     const std::string& name) const {
  auto it = textures_.find(name);
  if (it == textures_.end()) params.fail(key, "unknown texture '" + name + "'");
  return it->second;
}

}  // namespace lancer
