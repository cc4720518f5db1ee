// Shadow methods: how a light's shadow test is answered. `ray` (the default) is the
// core's traced transparent shadow (core/integrators/shadow_rays.h) and has no object:
// a light whose shadowMethod is null traces, so a scene that names no other method
// pays one pointer test per shadow ray. Any other method (deep shadow maps from the
// hair plugin, later shadow z-buffers, shadow volumes, ...) is a type in the open
// category "shadow_method", built by name from the light's "shadow_method" string:
//
//   {"type": "point", ..., "shadow_method": "deep_shadows", "shadow_map": {"resolution": 128}}
//
// Its factory receives the light's own Params (it reads its knobs from them, e.g. the
// "shadow_map" object) before the light itself is built; then bind() sees the built
// light (to refuse lights it cannot serve and to require its pass). After the passes ran,
// render() calls prepare() once per render: a method finds its pass result there and
// keeps the pointer, never looking it up per shadow ray.
#pragma once
#include <cstddef>
#include <string>

#include "core/math/vec.h"
#include "core/plugin/registry.h"

namespace lancer {

class Light;
class Params;
class BuildContext;
struct Scene;
struct LightSample;
struct RayCounters;

// The category shadow methods register in: LANCER_REGISTER_IN(ShadowMethod, "shadow_method", name, f).
inline const TypeCategory kShadowMethodCategory{"shadow_method"};

class ShadowMethod {
 public:
  virtual ~ShadowMethod() = default;
  // The light is built; `index` is its place in scene.lights and params are the light's
  // (lightParams.fail("shadow_method", ...) names the key in errors). Requires passes here.
  virtual void bind(const Light& /*light*/, size_t /*index*/, const Params& /*lightParams*/, BuildContext&) {}
  // Once per render, after the passes ran and before the first tile.
  virtual void prepare(const Scene&) {}
  // The transmittance in [0, 1] of the light sample ls seen from p (error box pError,
  // geometric normal ng; both zero for a point in a medium), as shadowTransmittance.
  virtual float transmittance(const Scene& scene, const Vec3f& p, const Vec3f& pError, const Vec3f& ng,
                              const LightSample& ls, RayCounters& counters) const = 0;
  // Whether transmittance() accounts for the scene's media, so that an integrator that
  // tracks media may ask it instead of tracing through them (a deep shadow map built with
  // the media). Default: no, the integrator traces.
  virtual bool holdsMedia() const { return false; }
  std::string type;  // its name in the category ("deep_shadows")
};

}  // namespace lancer
