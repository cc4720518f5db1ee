// Materials: the BRDF of a surface, the same function under every integrator, plus
// the keys every material shares (kr, kt, ior, emission, two_sided, transparency).
#pragma once
#include <string>

#include "core/textures/texture.h"

namespace lancer {

class Params;
class BuildContext;

// The local frame at a shading point. n and ng are unit and face the outgoing direction wo.
struct ShadingContext {
  Vec3f p, n, ng, wo;
  TextureQuery texture;
};

// The seed's transparency: a constant t, or for curved surfaces (Kay and Greenberg)
// t = t_min + (t_max - t_min) (1 - (1 - n_z)^m) with n_z = |N . d|, so that a thin
// shell is more opaque towards its silhouette.
struct Transparency {
  enum class Kind { None, Constant, Curved };
  Kind kind = Kind::None;
  float t = 0, tMin = 0, tMax = 0, m = 1;

  float at(float nz) const {
    switch (kind) {
      case Kind::None: return 0;
      case Kind::Constant: return t;
      case Kind::Curved: return tMin + (tMax - tMin) * (1 - std::pow(1 - std::min(1.0f, std::abs(nz)), m));
    }
    return 0;
  }
  bool enabled() const { return kind != Kind::None && !(kind == Kind::Constant && t == 0); }
};

class Material {
 public:
  virtual ~Material() = default;
  // f(wo, wi) for wi on the side of n (reflection only; transmission is kt's ideal lobe).
  virtual Color brdf(const ShadingContext& sc, const Vec3f& wi) const = 0;
  // The diffuse reflectance kd: the ambient term's factor and the albedo AOV.
  virtual Color diffuse(const ShadingContext& sc) const = 0;
  virtual bool usesTextures() const;

  ColorInput kr, kt;
  float ior = 1.5f;
  Color emission;
  bool twoSided = false;
  Transparency transparency;
  std::string name;

 protected:
  // Reads the shared keys; subclasses call it from their constructor.
  void readCommon(const Params& params, BuildContext& context);
};

// Emits `radiance` and reflects nothing: the visible surface of an `area` light.
class EmitterMaterial final : public Material {
 public:
  EmitterMaterial(const Color& radiance, bool twoSidedEmission) {
    emission = radiance;
    twoSided = twoSidedEmission;
  }
  Color brdf(const ShadingContext&, const Vec3f&) const override { return Color(0.f); }
  Color diffuse(const ShadingContext&) const override { return Color(0.f); }
};

// Fresnel reflectance of a dielectric interface for unpolarised light; eta = n_t / n_i.
float fresnelDielectric(float cosThetaI, float eta);

}  // namespace lancer
