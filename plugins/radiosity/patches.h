// Meshing for radiosity (seed 3.5.1: "discretise the environment into regions where the
// radiosity and the emission are constant"). The scene's diffuse triangle meshes become
// patches: two triangles that share an edge and form a planar convex quad make one quad
// patch, any other triangle a patch of its own. A patch is a bilinear map of the unit
// square,
//   p(s, t) = (1-s)(1-t) c0 + s(1-t) c1 + s t c2 + (1-s) t c3,
// with c3 = c2 for a triangle (the square collapsed onto it), so that every patch is
// subdivided, looked up and laid out in a light map the same way: its elements are the
// nodes of a binary tree over (s, t), each split across its longer side in the scene.
//
// An element's radiosity B is its exitance (W/m^2, the seed's "energy per unit area and
// time"); a Lambertian surface of exitance B has radiance B / pi.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/math/vec.h"

namespace lancer {
struct Scene;
}

namespace lancer::radiosity {

constexpr uint32_t kNoTriangle = ~0u;

struct Patch {
  uint32_t object = 0;                                 // the scene object (geometry id)
  uint32_t triangles[2] = {kNoTriangle, kNoTriangle};  // its mesh triangles: (c0,c1,c2), (c0,c2,c3)
  // Which corner each vertex of a triangle is, in the triangle's own order: the first
  // triangle's vertex k is corner cornerOf[0][k].
  uint8_t cornerOf[2][3] = {{0, 1, 2}, {0, 2, 3}};
  Vec3f c[4];
  Vec3f normal;  // unit, the side that emits and receives: the mesh's right-hand normal
  bool triangle = false;
  float area = 0;
  Color emission;     // exitance E = pi L_e on the front side
  uint32_t root = 0;  // its element tree in Mesh::elements

  Vec3f at(float s, float t) const {
    return c[0] * ((1 - s) * (1 - t)) + c[1] * (s * (1 - t)) + c[2] * (s * t) + c[3] * ((1 - s) * t);
  }
  // |dp/ds x dp/dt|: the area density of (s, t) (constant for a parallelogram).
  float jacobian(float s, float t) const;
  // (s, t) of a point on the plane of the patch (Newton on the bilinear map, from the
  // affine guess; exact in one step for parallelograms and triangles).
  Vec2f inverse(const Vec3f& p) const;
};

struct Element {
  uint32_t patch = 0;
  float s0 = 0, s1 = 1, t0 = 0, t1 = 1;
  int32_t child = -1;  // the first of its two children (the second is child + 1); -1: a leaf
  uint8_t axis = 0;    // 0: split at the middle of s, 1: of t
  uint8_t depth = 0;
  Vec3f centre;
  float area = 0;
  Color reflectance;  // rho, per channel
  Color emission;     // E (the patch's)
  Color direct;       // irradiance from the lights that are not patches (point, spot, sun, sky)
  Color radiosity;    // B
  Color gathered;     // irradiance gathered through links (hierarchical solver)

  bool leaf() const { return child < 0; }
  Vec3f corner(const Patch& p, int k) const { return p.at(k == 1 || k == 2 ? s1 : s0, k >= 2 ? t1 : t0); }
};

// A triangle that hides but is not solved for (glass, mirrors: not diffuse), for the
// hemicube; traced rays see every surface anyway.
struct Occluder {
  Vec3f v[3];
};

struct MeshingOptions {
  float elementSize = 0;  // the longest element edge, scene units (0: the patches as they are)
  bool twoSided = false;  // a second, flipped patch for the back of every surface
};

struct Mesh {
  std::vector<Patch> patches;
  std::vector<Element> elements;
  std::vector<Occluder> occluders;
  // Per scene object: its triangles' patch (kNoTriangle when not baked) and which of the
  // patch's triangles it is (0 or 1); with twoSided, backPatch[o][tri] the flipped one.
  std::vector<std::vector<uint32_t>> frontPatch, backPatch;
  std::vector<std::vector<uint8_t>> triangleSlot;
  std::vector<std::string> notes;  // objects left out, and why
  float totalArea = 0;

  // Splits element e in two (across its longer side in the scene); returns the first child.
  uint32_t split(uint32_t e);
  // Splits every leaf under e until its longest edge is at most size.
  void subdivide(uint32_t e, float size);
  // The leaf under e that contains (s, t).
  uint32_t leafAt(uint32_t e, float s, float t) const;
  // Leaves in tree order (patch by patch).
  std::vector<uint32_t> leaves() const;
  float edgeLength(const Element& e, int axis) const;
  // Fills centre and area (and inherits reflectance, emission) of a fresh element.
  void place(Element& e) const;
};

// Reflectance at a point of a patch: the material's diffuse() there (textures included).
Color reflectanceAt(const Scene& scene, const Patch& patch, const Vec3f& p);

// Builds the patches of every top-level object with a triangle mesh and a material that
// reflects diffusely or emits, subdivided to options.elementSize.
Mesh buildMesh(const Scene& scene, const MeshingOptions& options);

}  // namespace lancer::radiosity
