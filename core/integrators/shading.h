// From a ray's hit to what a material shades: the SurfaceHit, the normals faced towards
// the viewer, the texture query with the pixel footprint from the ray differentials,
// and the bump- or normal-mapped shading normal. Every integrator builds its
// ShadingContext here, so all of them see the same surface.
#pragma once
#include "core/scene/scene.h"

namespace lancer {

struct ShadedHit {
  const SceneObject* object = nullptr;
  SurfaceHit hit;
  ShadingContext sc;
  // How the (face-forwarded, unperturbed) shading normal changes towards the
  // neighbouring pixels: curved mirrors and lenses spread ray differentials.
  Vec3f dndx, dndy;
};

ShadedHit shadeHit(const Scene& scene, const Ray& ray, const RayDifferential& differential, const RayHit& rh);

// Fills q's footprint (dpdx, dpdy, du/dx, ...) where the differential's rays meet the
// tangent plane of the hit; leaves it zero when they miss it (grazing) or are invalid.
void computeFootprint(const SurfaceHit& hit, const RayDifferential& differential, TextureQuery& q);

// The differentials of the mirror ray wi and of the ray refracted into wi with
// eta = n_i / n_t (Igehy 1999): p moves by dpdx, the direction by the derivative of the
// reflection or refraction law along the footprint.
RayDifferential reflectDifferential(const ShadedHit& s, const RayDifferential& in, const Vec3f& wi);
RayDifferential refractDifferential(const ShadedHit& s, const RayDifferential& in, const Vec3f& wi,
                                    float eta);

// The factor that hides the terminator of a perturbed normal (Estevez, Kulla et al.'s
// bump shadowing): G = min(1, (ng.wi) / ((ns.wi)(ng.ns))), shadowing -G^3 + G^2 + G.
// 1 when the normal was not perturbed, or its material asks for "shadowing": false.
float bumpShadowing(const ShadingContext& sc, const Vec3f& wi);

// A perturbed normal bent back towards ng until the mirror direction of wo lies above
// the geometric surface (a normal that faces away from the eye would shade black).
Vec3f keepReflectionAbove(const Vec3f& ns, const Vec3f& ng, const Vec3f& wo);

}  // namespace lancer
