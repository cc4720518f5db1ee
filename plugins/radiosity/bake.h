// The bake: what the radiosity pass hands the integrator, and what the cache keeps. It
// holds the solved element trees with the radiosity at every leaf's corners (per vertex,
// seed 3.2.3.3: the mean of the leaves that meet there on the same surface, interpolated
// over the leaf), and, in light-map mode, the atlas those values were sampled into.
//
// A lookup goes from a hit (object, triangle, barycentrics, side) to the patch and its
// (s, t), then either down the tree to the leaf, whose corner values are interpolated
// bilinearly (Gouraud over quads), or into the atlas at the patch's chart, filtered
// bilinearly. The light map's (u, v) are the patch's (s, t) placed in its chart: the
// second UV set of every baked triangle, made by lancer, not by an unwrapper.
#pragma once
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "core/passes/pass.h"
#include "plugins/radiosity/lightmap.h"
#include "plugins/radiosity/patches.h"

namespace lancer::radiosity {

class RadiosityBake final : public PassResult {
 public:
  enum class Mode { Vertex, LightMap };

  struct Node {
    float split = 0;     // where the node splits (s or t), internal nodes
    int32_t child = -1;  // first child, -1: leaf
    uint8_t axis = 0;
    float s0 = 0, s1 = 1, t0 = 0, t1 = 1;
    // Leaves: the reflected radiosity B - E at (s0,t0), (s1,t0), (s1,t1), (s0,t1) (emitters
    // show their own emission, as under every integrator).
    Color corner[4];
  };
  struct BakedPatch {
    Patch patch;                 // corners, root node, which corner each triangle vertex is
    Chart chart;                 // light map
    bool parallelogram = false;  // (s, t) is affine in the triangles' barycentrics
  };
  struct LightMapOptions {
    float texelsPerUnit = 0;  // 0: chosen so that the atlas is about `width` texels square
    int padding = 2;
    int width = 1024;
  };

  Mode mode = Mode::Vertex;
  std::vector<BakedPatch> patches;
  std::vector<Node> nodes;
  // Per object (geometry id), per triangle: the patch of its front and back, kNoTriangle when
  // not baked; the triangle's slot in its patch.
  std::vector<std::vector<uint32_t>> frontPatch, backPatch;
  std::vector<std::vector<uint8_t>> triangleSlot;
  LightMap lightMap;
  nlohmann::ordered_json stats;  // the report's figures (elements, links, residual, ...)

  // Made from a solved mesh.
  // Made from a solved mesh; light maps are laid out and sampled when mode is LightMap.
  static std::unique_ptr<RadiosityBake> fromMesh(const Mesh& mesh, Mode mode,
                                                 const LightMapOptions& lightMap);

  bool baked(uint32_t object) const { return object < frontPatch.size() && !frontPatch[object].empty(); }
  // The reflected radiosity B - E (exitance, W/m^2) at barycentrics (b1, b2) of triangle tri of object,
  // seen from the front (the side of its right-hand normal) or the back. False when that
  // side of the triangle is not baked.
  bool lookup(uint32_t object, uint32_t tri, float b1, float b2, bool front, Color& radiosity) const;
  // The radiosity of a patch at (s, t), from its leaves (independent of the mode).
  Color atLeaves(uint32_t patch, float s, float t) const;

  void write(std::ostream& out) const override;
  static std::unique_ptr<RadiosityBake> read(std::istream& in);
  nlohmann::ordered_json summary() const override { return stats; }
};

}  // namespace lancer::radiosity
