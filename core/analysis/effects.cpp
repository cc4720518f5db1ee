#include "core/analysis/effects.h"

#include "core/integrators/integrator.h"
#include "core/lights/environment_light.h"
#include "core/media/medium.h"

#include <set>
#include <sstream>

namespace lancer {

namespace {

std::string quotedList(const std::set<std::string>& names, size_t limit = 4) {
  std::string out;
  size_t i = 0;
  for (const std::string& n : names) {
    if (i == limit) {
      out += ", and " + std::to_string(names.size() - limit) + " more";
      break;
    }
    out += (i ? ", '" : "'") + n + "'";
    ++i;
  }
  return out;
}

std::string lightLabel(const Light& light, size_t index) {
  std::string label = "lights[" + std::to_string(index) + "] (" + light.type;
  if (!light.name.empty()) label += " '" + light.name + "'";
  return label + ")";
}

// --- media: kept in one function, to move to the media's own declared effect ---
// Runs under path when the camera or an object names a medium; under whitted (and aov)
// media count as vacuum, and null surfaces are cut-outs for every ray.
Effect analyseMedia(const Scene& scene) {
  Effect e{"media", false, ""};
  std::set<std::string> used, boundaries;
  auto use = [&](MediumId id, const std::string& where) {
    if (id != kVacuum) used.insert("'" + scene.medium(id)->name + "' " + where);
  };
  use(scene.cameraMedium, "around the camera");
  for (const SceneObject& o : scene.objects) {
    use(o.interior, "inside " + o.name);
    use(o.exterior, "outside " + o.name);
    if (o.material->nullSurface) boundaries.insert(o.name);
  }
  const std::string& type = scene.integratorSettings.type;
  if (scene.media.empty()) {
    e.why = "the scene declares no media";
  } else if (used.empty()) {
    e.why = std::to_string(scene.media.size()) + " medium(s) declared, but neither the camera nor an object names one";
  } else if (type != "path") {
    e.why = "under '" + type + "' media count as vacuum (only path tracks them)";
  } else {
    e.runs = true;
    std::string list;
    size_t i = 0;
    for (const std::string& u : used) {
      if (i++ == 4) {
        list += ", and " + std::to_string(used.size() - 4) + " more";
        break;
      }
      list += (list.empty() ? "" : ", ") + u;
    }
    e.why = list + ": null-collision tracking against the majorant, ratio tracking on shadow rays, MIS with phase sampling";
  }
  if (!boundaries.empty())
    e.why += "; null surfaces " + quotedList(boundaries) + (e.runs ? " are medium boundaries" : " are passed as cut-outs");
  return e;
}

}  // namespace

Effects analyseEffects(const Scene& scene) {
  Effects e;
  bool lighting = scene.integrator->usesLighting();
  bool path = scene.integratorSettings.type == "path";
  bool secondary = lighting && scene.integratorSettings.maxDepth >= 2;
  std::string depthNote = lighting ? "max_depth " + std::to_string(scene.integratorSettings.maxDepth) +
                                         " leaves no segment after the camera ray"
                                   : "the '" + scene.integratorSettings.type + "' integrator traces camera rays only";

  // The materials that objects actually use: a material nobody uses calls for nothing.
  std::set<const Material*> used;
  size_t castingShadows = 0;
  std::set<std::string> reflective, transmissive, transparent, textured, emissive, gouraud, gouraudFallback;
  std::set<std::string> bumped, cutout;
  for (const SceneObject& o : scene.objects) {
    used.insert(o.material);
    if (o.castsShadows) ++castingShadows;
    if (o.shading == ShadingMode::Gouraud) (o.shape->triangleMesh() ? gouraud : gouraudFallback).insert(o.name);
  }
  for (const Material* m : used) {
    std::string label = m->name.empty() ? "(unnamed)" : m->name;
    if (!m->kr.isZero()) reflective.insert(label);
    if (!m->kt.isZero()) transmissive.insert(label);
    if (m->transparency.enabled()) transparent.insert(label);
    if (m->usesTextures()) textured.insert(label);
    if (!isBlack(m->emission)) emissive.insert(label);
    if (m->normalPerturbation.enabled()) bumped.insert(label);
    if (m->alpha.enabled()) cutout.insert(label);
  }

  bool anyDirect = false, anyShadow = false;
  size_t areaLights = 0;
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    const Light& light = *scene.lights[i];
    bool runs = false;
    std::string why;
    bool environment = dynamic_cast<const EnvironmentLight*>(&light) != nullptr;
    if (light.isAmbient()) {
      why = path ? "under path an ambient light is a constant environment (sampled; camera rays do not see it)"
                 : "an ambient light is unshadowed by definition";
      e.ambient = lighting;
    } else if (environment && !path) {
      why = "under '" + scene.integratorSettings.type + "' an environment lights only the rays that leave the scene";
    } else if (!secondary) {
      why = depthNote + " (no direct lighting)";
    } else if (!light.shadows) {
      why = "the light has shadows: false";
    } else if (castingShadows == 0) {
      why = "no object casts shadows";
    } else {
      runs = true;
      why = "shadows: true and " + std::to_string(castingShadows) + " object(s) cast shadows";
      if (light.isArea()) why += "; " + std::to_string(light.sampleCount()) + " sample(s) per shading point";
    }
    if (!light.isAmbient() && secondary && (path || !environment)) anyDirect = true;
    if (light.isArea()) ++areaLights;
    e.shadowRays.push_back(runs);
    anyShadow = anyShadow || runs;
    e.list.push_back({"shadow_rays " + lightLabel(light, i), runs, why});
  }

  e.list.push_back({"direct_lighting", anyDirect,
                    anyDirect ? "the scene has lights other than ambient"
                              : (secondary ? "the scene has no lights other than ambient" : depthNote)});
  e.areaLights = areaLights > 0 && anyDirect;
  e.list.push_back({"area_light_sampling", e.areaLights,
                    areaLights ? std::to_string(areaLights) + " area light(s): soft shadows and penumbrae"
                               : "no area lights"});
  e.list.push_back({"ambient", e.ambient, e.ambient ? "an ambient light is present" : "no ambient light"});

  e.refraction = secondary && !transmissive.empty();
  e.list.push_back({"refraction", e.refraction,
                    transmissive.empty() ? "no material in use has kt > 0"
                                         : (secondary ? "kt > 0 in " + quotedList(transmissive) : depthNote)});
  // Total internal reflection sends the kt weight to the mirror ray: transmissive
  // materials call for reflection rays as well.
  e.reflection = secondary && (!reflective.empty() || !transmissive.empty());
  std::string reflectWhy;
  if (!reflective.empty()) reflectWhy = "kr > 0 in " + quotedList(reflective);
  if (!transmissive.empty())
    reflectWhy += std::string(reflectWhy.empty() ? "" : "; ") + "total internal reflection in " + quotedList(transmissive);
  if (reflectWhy.empty()) reflectWhy = "no material in use has kr > 0 or kt > 0";
  else if (!secondary) reflectWhy = depthNote;
  e.list.push_back({"reflection", e.reflection, reflectWhy});

  e.transparency = secondary && !transparent.empty();
  e.list.push_back({"transparency", e.transparency,
                    transparent.empty() ? "no material in use has a transparency"
                                        : (secondary ? "transparency in " + quotedList(transparent) : depthNote)});
  e.transparentShadows = anyShadow && !transparent.empty();
  e.list.push_back({"transparent_shadows", e.transparentShadows,
                    e.transparentShadows ? "shadow rays pass transparent surfaces, attenuated by t"
                                         : (transparent.empty() ? "no transparent surface" : "no shadow rays")});

  e.textures = !textured.empty();
  e.list.push_back({"textures", e.textures,
                    textured.empty() ? "no material in use takes a texture" : "textures in " + quotedList(textured)});
  e.bump = !bumped.empty();
  e.list.push_back({"bump_mapping", e.bump,
                    e.bump ? "bump or normal_map in " + quotedList(bumped) : "no material in use perturbs its normal"});
  e.alphaCutouts = !cutout.empty();
  e.list.push_back({"alpha_cutouts", e.alphaCutouts,
                    e.alphaCutouts ? "alpha < 1 in " + quotedList(cutout) + ": camera, secondary and shadow rays skip the holes"
                                   : "no material in use has an alpha"});
  std::set<std::string> filtered;
  if (e.textures)
    for (const auto& t : scene.textures)
      if (t->usesFootprint()) filtered.insert(t->name.empty() ? "(unnamed)" : t->name);
  e.rayDifferentials = !filtered.empty() || e.bump;
  std::string differentialsWhy = "no texture filters over a pixel footprint and no bump mapping";
  if (e.rayDifferentials) {
    std::vector<std::string> reasons;
    if (!filtered.empty()) reasons.push_back("textures " + quotedList(filtered) + " filter over the pixel footprint");
    if (e.bump) reasons.push_back("bump mapping differentiates at the footprint's scale");
    differentialsWhy = reasons[0] + (reasons.size() > 1 ? "; " + reasons[1] : "");
  }
  e.list.push_back({"ray_differentials", e.rayDifferentials, differentialsWhy});
  e.emission = !emissive.empty();
  e.list.push_back({"emission", e.emission,
                    emissive.empty() ? "no emitting surface" : "emission in " + quotedList(emissive)});
  e.gouraud = !gouraud.empty() && !path;
  std::string gouraudWhy = gouraud.empty() ? "no mesh asks for shading: gouraud"
                                           : "per-vertex lighting for " + quotedList(gouraud);
  if (!gouraudFallback.empty()) gouraudWhy += "; " + quotedList(gouraudFallback) + " have no vertices and fall back to phong";
  if (path && !gouraud.empty()) gouraudWhy = "the path integrator shades every hit (gouraud meshes are shaded as phong)";
  e.list.push_back({"gouraud_vertex_lighting", e.gouraud, gouraudWhy});
  // What the environment and the path integrator call for.
  size_t environments = environmentLights(scene.lights).size();
  bool background = !isBlack(scene.background) && environments == 0;
  std::string envWhy = environments ? std::to_string(environments) + " environment light(s)" : "no environment light";
  if (path && background) envWhy += "; under path the background is a constant environment lighting the scene";
  else if (background) envWhy += "; rays that leave the scene see the background";
  e.list.push_back({"environment", lighting && (environments > 0 || (path && background)), envWhy});
  bool pathLights = !scene.lights.empty();
  bool nee = path && secondary && (pathLights || background);
  e.list.push_back({"next_event_estimation", nee,
                    !path ? "only the path integrator samples lights with MIS"
                          : (!secondary ? depthNote
                                        : (nee ? "one light sample per vertex, MIS (power heuristic) with BSDF sampling"
                                               : "the scene has no lights"))});
  bool indirect = path && scene.integratorSettings.maxDepth >= 3;
  e.list.push_back({"indirect_lighting", indirect,
                    !path ? "only the path integrator follows diffuse and glossy interreflection"
                          : (indirect ? "max_depth " + std::to_string(scene.integratorSettings.maxDepth) + ": BSDF-sampled paths"
                                      : "max_depth " + std::to_string(scene.integratorSettings.maxDepth) + " stops at direct light")});
  bool roulette = path && scene.integratorSettings.maxDepth > 3;
  e.list.push_back({"russian_roulette", roulette,
                    !path ? "the path integrator's termination"
                          : (roulette ? "from the 4th segment on, and below min_contribution (unbiased)"
                                      : "max_depth <= 3: every path runs to its end")});
  Effect media = analyseMedia(scene);
  e.media = media.runs;
  e.list.push_back(media);
  e.depthOfField = scene.camera->hasLens();
  e.list.push_back({"depth_of_field", e.depthOfField,
                    e.depthOfField ? "the camera has aperture > 0 (thin lens)" : "pinhole camera (aperture 0)"});
  return e;
}

}  // namespace lancer
