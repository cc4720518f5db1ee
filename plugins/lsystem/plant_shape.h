// PlantShape: a plant (plant_geometry.h) in the scene, traced by Embree.
//
// Each piece goes to an Embree scene of its own (one Embree device for the whole plant,
// built with the shape, so that its figures reach the report before the scene's build): its
// branches as round linear curves (cones with a radius at each end), its leaves as
// triangles. The plant is one user geometry in the scene, one primitive a part: Embree's
// BVH over the parts' bounds finds the parts a ray may meet, and each part's intersect
// moves the ray into its piece's space (in double, by the inverse of the part's placement)
// and traces the piece's scene. So a repeated branch costs its memory once, and the plant
// can itself sit in a prototype that is instanced (a forest): Embree's own instance level
// is left to the scene.
//
// A hit keeps Embree's u, v of the piece's primitive; the primitive's index in its piece
// (branches first, then leaves) travels in the bits of RayHit::ng.x, which only this shape
// reads. SurfaceHit::primId is the primitive's index in the flattened plant (parts in
// order), which the attribute "color" reads:
//   color   the shape's colours[index], the index being the turtle's colour (its ' count)
//           plus the part's offset, clamped to the last colour
// The branch hit is core/geometry/curves.h's (uv = (u along the cone, h across it)); a leaf
// has uv = its barycentrics (b1, b2), dpdu, dpdv its edges, and the normal of its plane.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/geometry/shape.h"
#include "core/scene/instance_transform.h"
#include "plugins/lsystem/plant_geometry.h"

namespace lancer::lsystem {

class PlantShape final : public Shape, public UserGeometry {
 public:
  PlantShape(PlantGeometry plant, const Transform& toWorld, std::vector<Color> colors,
             std::string description);
  ~PlantShape() override;

  uint32_t attach(EmbreeScene& scene, uint32_t mask) override;
  SurfaceHit surfaceHit(const Ray& ray, const RayHit& hit) const override;
  float area() const override { return float(totalArea_); }
  SurfaceSample sampleArea(Vec2f u, float uPick) const override;
  const UserGeometry* userGeometry() const override { return this; }
  uint32_t userPrimitiveCount() const override { return uint32_t(parts_.size()); }
  std::string describe() const override;
  bool attribute(const std::string& name, uint32_t primId, Vec2f uv, Color& value) const override;

  void bounds(uint32_t part, Vec3f& lower, Vec3f& upper) const override;
  bool intersect(uint32_t part, const Ray& ray, RayHit& hit) const override;
  bool occluded(uint32_t part, const Ray& ray) const override;

  // What Embree holds for the plant's pieces (bytes) and how long their build took
  // (seconds): the report's figures.
  int64_t memoryBytes() const;
  double buildSeconds() const { return buildSeconds_; }
  const PlantGeometry& geometry() const { return plant_; }

 private:
  struct Piece;
  struct Part {
    uint32_t piece;
    InstanceTransform xf;  // the piece's space to the world
    bool identity;
    const Transform* toPlant;  // the piece's space to the plant's (objectP), plant_.parts' own
    uint32_t colorOffset;
    uint32_t firstPrimitive;  // in the flattened plant
    double area;
  };
  void buildPieces();  // the pieces' Embree scenes, from the constructor
  Ray toPiece(const Part& part, const Ray& ray) const;
  SurfaceHit pieceHit(const Piece& piece, uint32_t index, const Ray& ray, const RayHit& hit) const;

  PlantGeometry plant_;
  std::vector<std::unique_ptr<Piece>> pieces_;
  std::vector<Part> parts_;
  std::vector<double> partAreaCdf_;
  std::vector<Color> colors_;
  std::string description_;
  double totalArea_ = 0;
  double buildSeconds_ = 0;
};

}  // namespace lancer::lsystem
