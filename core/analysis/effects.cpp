#include "core/analysis/effects.h"

#include <set>

#include "core/integrators/integrator.h"
#include "core/media/medium.h"

namespace lancer {

std::string lightLabel(const Light& light, size_t index) {
  std::string label = "lights[" + std::to_string(index) + "] (" + light.type;
  if (!light.name.empty()) label += " '" + light.name + "'";
  return label + ")";
}

namespace {

std::string quoted(const std::string& name) {
  return "'" + name + "'";
}

// The entries every report has, in report order, each with its reason when nothing in
// the scene calls for it. Parts and plugins may declare more.
void declareReportEntries(EffectsBuilder& b, const Scene& scene,
                          const std::vector<std::string>& gouraudFallback) {
  for (size_t i = 0; i < scene.lights.size(); ++i)
    b.declare("shadow_rays " + lightLabel(*scene.lights[i], i), "");
  b.declare("direct_lighting", "the scene has no lights other than ambient");
  b.declare("area_light_sampling", "no area lights");
  b.declare("ambient", "no ambient light");
  b.declare("refraction", "no material in use has kt > 0");
  b.declare("reflection", "no material in use has kr > 0 or kt > 0");
  b.declare("transparency", "no material in use has a transparency");
  b.declare("transparent_shadows", "no transparent surface");
  b.declare("textures", "no material in use takes a texture");
  b.declare("bump_mapping", "no material in use perturbs its normal");
  b.declare("alpha_cutouts", "no material in use has an alpha");
  b.declare("ray_differentials", "no texture filters over a pixel footprint and no bump mapping");
  b.declare("emission", "no emitting surface");
  b.declare("gouraud_vertex_lighting",
            gouraudFallback.empty()
                ? "no mesh asks for shading: gouraud"
                : quotedList(gouraudFallback) + " have no vertices and fall back to phong");
  b.declare("environment", "no environment light");
  b.declare("next_event_estimation",
            "the integrator does not sample lights (next-event estimation with MIS)");
  b.declare("indirect_lighting", "the integrator does not follow diffuse and glossy interreflection");
  b.declare("russian_roulette", "the integrator does not end paths by Russian roulette");
  b.declare("depth_of_field", "pinhole camera (aperture 0)");
  b.declare("media", "no medium in the scene");
  // What the core's shared functions (shadeHit, the cut-out visibility, shadow rays,
  // the render loop's differentials and lens) do under every integrator.
  for (const char* e : {"textures", "bump_mapping", "alpha_cutouts", "ray_differentials",
                        "transparent_shadows", "depth_of_field"})
    b.handle(e);
}

}  // namespace

void analyseEffects(Scene& scene, const Integrator& integrator) {
  const IntegratorSettings& settings = integrator.settings;
  // Objects first: the gouraud fallback shapes their entry's reason.
  std::set<const Material*> used;
  std::vector<const Material*> usedInOrder;
  std::vector<std::string> gouraud, gouraudFallback;
  size_t castingShadows = 0;
  scene.forEachSurface([&](const SceneObject& o) {  // instances count by their prototypes' objects
    if (used.insert(o.material).second) usedInOrder.push_back(o.material);
    if (o.castsShadows) ++castingShadows;
    if (o.shading == ShadingMode::Gouraud)
      (o.shape->triangleMesh() ? gouraud : gouraudFallback).push_back(quoted(o.name));
  });

  EffectsBuilder b;
  declareReportEntries(b, scene, gouraudFallback);
  integrator.declareEffects(b, scene);

  for (const Material* m : usedInOrder) m->declareEffects(b);
  for (const std::string& name : gouraud)
    b.request("gouraud_vertex_lighting", "per-vertex lighting for", name);
  if (!gouraud.empty() && !gouraudFallback.empty())
    b.request("gouraud_vertex_lighting", "{} have no vertices and fall back to phong",
              quotedList(gouraudFallback));
  for (size_t i = 0; i < scene.lights.size(); ++i)
    scene.lights[i]->declareEffects(b, lightLabel(*scene.lights[i], i));
  scene.camera->declareEffects(b);
  // Media: each medium the camera or an object names declares what it needs there.
  auto declareMedium = [&](MediumId id, const std::string& where) {
    if (id != kVacuum) scene.medium(id)->declareEffects(b, where);
  };
  declareMedium(scene.cameraMedium, "around the camera");
  std::vector<std::string> nullBoundaries;
  scene.forEachSurface([&](const SceneObject& o) {
    o.shape->declareEffects(b, quoted(o.name));
    declareMedium(o.interior, "inside " + o.name);
    declareMedium(o.exterior, "outside " + o.name);
    if (o.material->nullSurface) nullBoundaries.push_back(quoted(o.name));
  });
  if (b.requested("media") && !nullBoundaries.empty())
    b.request("media", "null surfaces {} are medium boundaries", quotedList(nullBoundaries));
  if (!scene.media.empty() && !b.requested("media"))
    b.decide("media", false,
             std::to_string(scene.media.size()) +
                 " medium(s) declared, but neither the camera nor an object names one");
  if (b.requested("textures"))
    for (const auto& t : scene.textures)
      if (t->usesFootprint())
        b.request("ray_differentials", "textures {} filter over the pixel footprint",
                  quoted(t->name.empty() ? "(unnamed)" : t->name));

  // Shadow rays, per light: the light's shadows key, the objects that cast shadows, and
  // whether the integrator lights from it at all.
  bool direct = b.runs("direct_lighting");
  std::string noSecondary = integrator.noSecondaryRaysReason();
  std::string noDirect = noSecondary.empty() ? "the '" + settings.type + "' integrator does no direct lighting"
                                             : noSecondary + " (no direct lighting)";
  scene.shadowRays.assign(scene.lights.size(), 0);
  bool anyShadow = false;
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    const Light& light = *scene.lights[i];
    bool runs = false;
    std::string why;
    if (light.isAmbient()) {
      why = "an ambient light is unshadowed by definition";
    } else if (light.isEnvironment() && !b.runs("next_event_estimation")) {
      why = "under '" + settings.type + "' an environment lights only the rays that leave the scene";
    } else if (!direct && !light.isEnvironment()) {
      why = noDirect;
    } else if (!light.shadows) {
      why = "the light has shadows: false";
    } else if (castingShadows == 0) {
      why = "no object casts shadows";
    } else {
      runs = true;
      why = "shadows: true and " + std::to_string(castingShadows) + " object(s) cast shadows";
      if (light.isArea()) why += "; " + std::to_string(light.sampleCount()) + " sample(s) per shading point";
    }
    scene.shadowRays[i] = runs;
    anyShadow = anyShadow || runs;
    b.decide("shadow_rays " + lightLabel(light, i), runs, why);
  }
  if (!anyShadow) b.block("transparent_shadows", "no shadow rays");
  // Passes last: one may depend on what the others decided (a light's deep shadow map
  // runs only when the light casts shadows, b.runs("shadow_rays " + lightLabel(...))).
  for (const auto& pass : scene.passes) pass->declareEffects(b);
  for (const auto& pass : scene.imagePasses) pass->declareEffects(b);

  scene.effects = b.finish("the '" + settings.type + "' integrator");
}

}  // namespace lancer
