#include "core/scene/scene.h"

#include "core/media/medium.h"

namespace lancer {

Scene::Scene() = default;
Scene::~Scene() = default;

}  // namespace lancer
