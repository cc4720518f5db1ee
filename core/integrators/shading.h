// From a ray's hit to what a material shades: the SurfaceHit, the normals faced towards
// the viewer, the texture query with the pixel footprint from the ray differentials,
// and the bump- or normal-mapped shading normal. Every integrator builds its
// ShadingContext here (the aov integrator, on texture-free scenes, only its frame:
// shadingFrame), so all of them see the same surface.
#pragma once
#include "core/effects/core_effects.h"
#include "core/geometry/triangle_mesh.h"
#include "core/scene/scene.h"

namespace lancer {

// The hit of rh on object. Triangle meshes, the common case, without the virtual call:
// their surfaceHit then inlines, and a caller that keeps the hit to itself pays only for
// the fields it reads.
inline SurfaceHit surfaceHitOf(const SceneObject& object, const Ray& ray, const RayHit& rh) {
  const TriangleMesh* mesh = object.shape->triangleMesh();
  return mesh ? mesh->surfaceHit(ray, rh) : object.shape->surfaceHit(ray, rh);
}

// The frame every integrator shades a hit in, before any texture: the direction to the
// viewer wo, whether it lies on the shape's outward side, the geometric normal faced to
// it, and the shading normal (hit.ns, or hit.ng when flat) as it is (outward) and faced to
// the same side as ng (n).
struct ShadingFrame {
  Vec3f wo, ng, outward, n;
  bool frontFace;
};

inline ShadingFrame shadingFrame(const SceneObject& object, const SurfaceHit& hit, const Ray& ray) {
  ShadingFrame f;
  f.wo = -normalize(ray.direction);
  f.frontFace = dot(hit.ng, f.wo) > 0;
  f.ng = f.frontFace ? hit.ng : -hit.ng;
  f.outward = object.shading == ShadingMode::Flat ? hit.ng : hit.ns;
  f.n = faceForward(f.outward, f.ng);
  return f;
}

struct ShadedHit {
  ShadedHit() = default;
  // The shape writes the hit in place, and the rest is cleared field by field: built as
  // an aggregate, the whole record (some 340 bytes) would be cleared first, on every ray.
  ShadedHit(const SceneObject& o, const Ray& ray, const RayHit& rh)
      : object(&o), hit(surfaceHitOf(o, ray, rh)) {}

  const SceneObject* object = nullptr;
  SurfaceHit hit;
  ShadingContext sc;
  // How the (face-forwarded, unperturbed) shading normal changes towards the
  // neighbouring pixels: curved mirrors and lenses spread ray differentials.
  Vec3f dndx, dndy;
};

// The part of shadeHit for scenes that read textures, trace ray differentials or bump:
// the texture query, the footprint, the perturbed normal. Out of line; outward is the
// unperturbed outward normal (ShadingFrame::outward).
void shadeTextured(const Scene& scene, const RayDifferential& differential, const RayHit& rh,
                   const Vec3f& outward, ShadedHit& s);

// Inline: every camera ray comes here, and a texture-free scene needs only the frame.
// sc.texture is then empty but for n, the unperturbed normal that transparency reads
// (nothing else looks a query up without textures).
inline ShadedHit shadeHit(const Scene& scene, const Ray& ray, const RayDifferential& differential,
                          const RayHit& rh) {
  const SceneObject& object = scene.objectOf(rh);
  ShadedHit s(object, ray, rh);
  ShadingFrame f = shadingFrame(object, s.hit, ray);
  ShadingContext& sc = s.sc;
  sc.p = s.hit.p;
  sc.wo = f.wo;
  sc.ng = f.ng;
  sc.frontFace = f.frontFace;
  const Effects& effects = scene.effects;
  if (effects.runs(effects::kTextures) || effects.runs(effects::kRayDifferentials) ||
      effects.runs(effects::kBump)) {
    shadeTextured(scene, differential, rh, f.outward, s);
  } else {
    sc.texture.n = f.outward;
    sc.n = f.n;
  }
  return s;
}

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
