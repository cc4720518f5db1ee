#include "core/media/media_params.h"

#include "core/media/medium.h"
#include "core/plugin/build_context.h"

namespace lancer {

namespace {

MediumId readMediumName(const Params& params, const std::string& key, const Scene& scene) {
  if (!params.has(key)) return kVacuum;
  std::string name = params.string(key);
  for (size_t i = 0; i < scene.media.size(); ++i)
    if (scene.media[i]->name == name) return MediumId(i + 1);
  std::string known;
  for (const auto& m : scene.media) known += (known.empty() ? "" : ", ") + m->name;
  params.fail(key, "unknown medium '" + name + "'" +
                       (known.empty() ? " (the scene has no media)" : " (known: " + known + ")"));
}

}  // namespace

void readMedia(const Params& root, BuildContext& context, Scene& scene) {
  if (root.has("materials") && root.raw("materials").is_object() &&
      root.raw("materials").contains(kNullMaterialName))
    root.object("materials")
        .fail(kNullMaterialName,
              "'null' is the built-in null material (a medium boundary); choose another name");
  if (!root.has("media")) return;
  Params table = root.object("media");
  for (const std::string& name : table.keys()) {
    auto medium = context.create<Medium>(TypeCategory::Medium, table.object(name));
    medium->name = name;
    scene.media.push_back(std::move(medium));
  }
}

void readObjectMedia(const Params& object, const Scene& scene, SceneObject& out) {
  out.interior = readMediumName(object, "interior", scene);
  out.exterior = readMediumName(object, "exterior", scene);
}

MediumId readCameraMedium(const Params& camera, const Scene& scene) {
  return readMediumName(camera, "medium", scene);
}

const Material* nullMaterial(Scene& scene) {
  for (const auto& m : scene.materials)
    if (m->nullSurface) return m.get();
  scene.materials.push_back(std::make_unique<NullMaterial>());
  return scene.materials.back().get();
}

}  // namespace lancer
