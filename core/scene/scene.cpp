#include "core/scene/scene.h"

namespace lancer {

Scene::Scene() = default;
Scene::~Scene() = default;

}  // namespace lancer
