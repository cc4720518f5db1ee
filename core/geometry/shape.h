// Shape: anything that puts surfaces into the Embree scene (triangle meshes, spheres,
// and the user geometry of plugins), and turns Embree's raw hit into a SurfaceHit.
#pragma once
#include <memory>
#include <string>

#include "core/geometry/embree_scene.h"
#include "core/geometry/ray.h"
#include "core/math/transform.h"

namespace lancer {

// The local geometry at a hit, in world space.
struct SurfaceHit {
  Vec3f p;           // the hit point
  Vec3f pError;      // bound on the rounding error of p, per component
  Vec3f ng;          // unit geometric normal, on the shape's outward (emitting) side
  Vec3f ns;          // unit shading normal, in the hemisphere of ng
  Vec2f uv;          // surface parameterisation
  Vec3f objectP;     // the point in the object's own space (solid textures)
  // Tangents of the parameterisation, dp/du and dp/dv, and the derivatives of the unit
  // shading normal, dn/du and dn/dv, all in world space. Shapes without a (u,v) leave
  // them zero: bump mapping then builds a frame around ns, and reflected ray
  // differentials treat the surface as locally flat.
  Vec3f dpdu, dpdv, dndu, dndv;
  uint32_t primId = 0;
  Vec2f barycentric; // Embree's (u, v) for triangles: weights of vertices 1 and 2
};

// A point sampled on a shape's surface, for area lights.
struct SurfaceSample {
  Vec3f p, pError, n;  // n: unit geometric normal
};

class TriangleMesh;
class Solid;
class EffectsBuilder;

class Shape {
 public:
  virtual ~Shape() = default;
  // Adds the surfaces to the scene with the given visibility mask; returns the geometry id.
  virtual uint32_t attach(EmbreeScene& scene, uint32_t mask) = 0;
  virtual SurfaceHit surfaceHit(const Ray& ray, const RayHit& hit) const = 0;
  // Fills dpdu, dpdv, dndu, dndv of a hit that surfaceHit left without them. Shapes for
  // which they cost as much as the rest of the hit (triangle meshes) compute them here,
  // only when a scene reads them (shadeHit, when the analysis runs ray differentials);
  // the others fill them in surfaceHit and leave this empty.
  virtual void addDerivatives(const RayHit&, SurfaceHit&) const {}

  virtual float area() const = 0;
  // Uniform by area: pdf 1 / area(). u in [0,1)^2, uPick in [0,1) picks a primitive.
  virtual SurfaceSample sampleArea(Vec2f u, float uPick) const = 0;

  // Triangle meshes expose their vertices (Gouraud shading); other shapes return null.
  virtual const TriangleMesh* triangleMesh() const { return nullptr; }
  // Shapes that are Embree user geometry return that view (for other accelerators).
  virtual const UserGeometry* userGeometry() const { return nullptr; }
  virtual uint32_t userPrimitiveCount() const { return 0; }
  // Closed shapes that can be CSG operands return their Solid view; others null.
  virtual const Solid* solid() const { return nullptr; }
  virtual std::string describe() const = 0;  // "mesh (12 triangles)", for reports
  // A named per-primitive attribute at a hit (primId and uv as in SurfaceHit): a hair
  // strand's "color". False when the shape has no attribute of that name; the texture
  // "attribute" (plugin textures) reads it, so any colour input can follow it.
  virtual bool attribute(const std::string& /*name*/, uint32_t /*primId*/, Vec2f /*uv*/, Color& /*value*/) const {
    return false;
  }
  // The effects this shape calls for in the scene (`label` names its object, e.g.
  // "'hair'"): none by default. A shape whose hits need more than the core's shading
  // (a groom that wants its deep shadow maps) requests them here.
  virtual void declareEffects(EffectsBuilder&, const std::string& /*label*/) const {}
};

// Reads an object's "transform" list (scale, rotate, translate, matrix) into one transform.
class Params;
Transform readTransform(const Params& params, const std::string& key);

}  // namespace lancer
