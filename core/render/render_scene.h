// RenderScene: a built Scene with the integrator that renders it. The scene itself (the
// built world) does not know its integrator; the loader, at the top, puts the two
// together, and render() takes both.
#pragma once
#include <memory>

#include "core/integrators/integrator.h"
#include "core/scene/scene.h"

namespace lancer {

struct RenderScene final : Scene {
  std::unique_ptr<Integrator> integrator;
};

}  // namespace lancer
