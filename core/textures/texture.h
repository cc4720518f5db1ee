// Textures: functions of the shading point that give a colour or a scalar. Any colour
// material parameter, `roughness`, `shininess`, `transparency`, `alpha`, `bump` and
// `normal_map` may name one
// ({"texture": NAME}); ColorInput holds either a constant or a texture.
//
// A query carries three views of the point (world, object space for solid textures,
// (u,v) for mapped images) and the footprint of one pixel there, from the ray
// differentials (see docs/textures.md): filtered textures integrate over it, bump
// mapping differentiates at its scale. A zero footprint asks for a point lookup.
#pragma once
#include <string>

#include "core/math/vec.h"

namespace lancer {

class Params;
class BuildContext;
class Shape;

// A linear map of 3-vectors (world to object space), row-major.
struct Linear3 {
  float m[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  Vec3f operator()(const Vec3f& v) const {
    return {m[0] * v.x + m[1] * v.y + m[2] * v.z, m[3] * v.x + m[4] * v.y + m[5] * v.z,
            m[6] * v.x + m[7] * v.y + m[8] * v.z};
  }
};

struct TextureQuery {
  Vec3f p;        // world space
  Vec3f objectP;  // object space: solid textures follow the object
  Vec2f uv;
  Vec3f n;        // unit shading normal before bump, world space, outward
  Vec3f objectN;  // the same normal in object space (unit), for box projections
  // The footprint of one pixel: how p and (u,v) change towards the neighbouring pixel
  // in x and in y. All zero when unknown (after a diffuse bounce): point lookups.
  Vec3f dpdx, dpdy;
  float dudx = 0, dvdx = 0, dudy = 0, dvdy = 0;
  // The parameterisation's tangents in world space; zero when the shape has none.
  Vec3f dpdu, dpdv;
  // World vectors to object space (dpdx, dpdu, ... for solid textures); null: identity.
  const Linear3* toObject = nullptr;
  // The shape hit and its primitive (Embree's primId), for textures that read the shape's
  // own attributes (Shape::attribute: a strand's colour); null outside shading.
  const Shape* shape = nullptr;
  uint32_t primId = 0;

  Vec3f objectVector(const Vec3f& v) const { return toObject ? (*toObject)(v) : v; }
  bool hasFootprint() const { return !isBlack(dpdx) || !isBlack(dpdy); }
};

class Texture {
 public:
  virtual ~Texture() = default;
  virtual Color evaluate(const TextureQuery& query) const = 0;
  // A scalar view (height for bump, t for transparency): the mean of the channels
  // unless the texture says otherwise (single-channel images give their channel).
  virtual float evaluateScalar(const TextureQuery& query) const;
  // Opacity for `alpha` cut-outs: an image's alpha channel when it has one, else the scalar.
  virtual float evaluateAlpha(const TextureQuery& query) const { return evaluateScalar(query); }
  // Exact derivatives of evaluateScalar() with respect to u and v, for analytic height
  // functions; false (the default) makes bump mapping take finite differences.
  virtual bool scalarDerivatives(const TextureQuery&, float& /*dFdu*/, float& /*dFdv*/) const { return false; }
  // An upper bound of evaluate() per channel (energy checks of materials).
  virtual Color maxValue() const = 0;
  // Whether lookups use the query's footprint (filtered images, band-limited noise):
  // only then does the renderer trace ray differentials for it.
  virtual bool usesFootprint() const { return false; }

  std::string name;  // its key in the scene's textures table (reports)
};

struct ColorInput {
  Color value;
  const Texture* texture = nullptr;
  std::string textureName;

  Color eval(const TextureQuery& q) const { return texture ? texture->evaluate(q) : value; }
  Color upperBound() const { return texture ? texture->maxValue() : value; }
  bool isZero() const { return !texture && isBlack(value); }
};

// A scalar parameter (roughness, shininess): a number, or a texture whose scalar
// (evaluateScalar) is the value itself.
struct ScalarInput {
  float value = 0;
  const Texture* texture = nullptr;
  std::string textureName;

  float eval(const TextureQuery& q) const { return texture ? texture->evaluateScalar(q) : value; }
};

// Reads key as a colour (number or triple) or as {"texture": NAME} from the scene's textures.
ColorInput readColorInput(const Params& params, const std::string& key, const Color& fallback,
                          BuildContext& context);
// Reads key as a number (positive when `positive`, else non-negative) or {"texture": NAME}.
ScalarInput readScalarInput(const Params& params, const std::string& key, double fallback, bool positive,
                            BuildContext& context);

}  // namespace lancer
