// Deep shadow maps (Lokovic and Veach, "Deep Shadow Maps", SIGGRAPH 2000): the result of
// the pass "deep_shadows" (deep_shadows_pass.cpp) and its lookup. docs/deep_shadows.md is
// the user documentation.
//
// A texel of an ordinary shadow map holds one depth; a texel of a deep shadow map holds a
// function: its visibility V(z), the fraction of the light leaving the light through the
// texel that reaches depth z. With S rays through the texel, ray k crossing surfaces at
// depths z_k1 < z_k2 < ... with transmittances tau_k1, tau_k2, ...,
//
//   V_k(z) = prod_{z_kj < z} tau_kj          (a step function: 1 before the first surface)
//   V(z)   = (1/S) sum_k V_k(z)              (the texel's average, L&V eq. 1 sampled)
//
// tau is exactly what the traced shadow ray multiplies in (shadowTransmittance,
// core/integrators/shadow_rays.cpp): a surface with a `transparency` passes t, every
// other surface blocks (tau = 0), objects with casts_shadows: false are not seen, alpha
// cut-outs are stepped over. V is non-increasing in z because every tau is in [0, 1].
//
// V is stored as a piecewise-linear function: vertices (z_i, v_i) by increasing z (two
// vertices at one depth make a step), V = v_0 before the first vertex and the last v after
// the last one; a texel that nothing crosses has no vertex (V = 1). The exact step
// function is compressed within +-epsilon (compressVisibility below).
//
// Depth is the distance from the light for point and spot lights, and the distance from
// the map's plane along the light's direction for directional lights.
#pragma once
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <vector>

#include "core/math/vec.h"
#include "core/passes/pass.h"

namespace lancer::hair {

struct VisibilityVertex {
  float depth = 0;
  float visibility = 1;
};

// Lokovic and Veach's greedy compression (their section 4.2): from the first sample,
// the longest segment whose line stays within +-epsilon of every sample it spans; its
// end is the origin of the next. `samples` is a piecewise-linear function by increasing
// depth (equal depths allowed: a step), non-increasing in visibility. The result:
//   - every sample is within epsilon of the result at the sample's depth (at a step, of
//     the result's value just before and just after it), so, both being linear between
//     samples, the whole function is;
//   - is non-increasing too (slopes are kept <= 0), and its values lie in [-epsilon, 1]
//     (a last segment may end up to epsilon below 0; evaluateVisibility clamps);
//   - has at most as many vertices as the samples.
// epsilon = 0 keeps the function exact (only collinear vertices are dropped).
std::vector<VisibilityVertex> compressVisibility(const std::vector<VisibilityVertex>& samples, float epsilon);

// V(depth) of a function of n vertices (see above; n = 0: 1). At a step (equal depths)
// the value after it.
float evaluateVisibility(const VisibilityVertex* v, size_t n, float depth);

class DeepShadowMap final : public PassResult {
 public:
  enum class Projection : uint8_t { Perspective, Orthographic };
  enum class Filter : uint8_t { Bilinear, Nearest };

  // The frame of one face: forward (the direction of the face's centre), right and up.
  struct Face {
    Vec3f forward, right, up;
  };

  Projection projection = Projection::Perspective;
  Filter filter = Filter::Bilinear;
  int resolution = 0;  // texels per side of a face
  int faceCount = 1;   // 6: a cube around a point light (or a wide spot)
  Face faces[6];
  // Perspective: the light's position, and tan of a face's half angle (1 for a cube face).
  // Orthographic: the centre of the map's plane (every texel ray starts on it) and the
  // half-width of the square it covers.
  Vec3f origin;
  float tanHalf = 1, halfWidth = 1;

  // offsets[texel] .. offsets[texel + 1] are the texel's vertices; texel =
  // (face * resolution + y) * resolution + x.
  std::vector<uint32_t> offsets;
  std::vector<VisibilityVertex> vertices;
  // Statistics of the build (for the report and docs): vertices of the exact functions.
  uint64_t exactVertices = 0;
  int raysPerTexel = 0;
  float epsilon = 0;

  // Sets up faces (not the texels) for a light: position/direction as LightProjection.
  void setPerspective(const Vec3f& position, const Vec3f& axis, float tanHalfAngle, bool cube);
  void setOrthographic(const Vec3f& direction, const Vec3f& centre, float radius);

  // The depth of a point as the map measures it.
  float depthOf(const Vec3f& p) const;
  // The ray through continuous texel coordinates (x, y) in [0, resolution]^2 of a face:
  // origin, and unit direction.
  void texelRay(int face, float x, float y, Vec3f& o, Vec3f& d) const;
  // Where p projects: face and continuous texel coordinates. False when p is outside the
  // map (behind a spot's face, outside a directional map's square): nothing was traced there.
  bool locate(const Vec3f& p, int& face, float& x, float& y) const;
  // A texel's width at a depth, in world units (at most: exact at a face's centre).
  float texelWidth(float depth) const;
  // The visibility of one texel at a depth.
  float texelVisibility(int face, int x, int y, float depth) const {
    size_t t = (size_t(face) * resolution + y) * resolution + x;
    return evaluateVisibility(vertices.data() + offsets[t], offsets[t + 1] - offsets[t], depth);
  }
  // The filtered visibility at p, looked up at depth(p) - bias: bilinear between the four
  // texels around p's projection (or the one under it, Filter::Nearest). 1 outside the map.
  float visibility(const Vec3f& p, float bias) const;
  // How far, in texels, the rays that a lookup reads may lie from the looked-up point
  // (per axis): a bilinear lookup reads texels whose centres are within 1 texel, each
  // of rays jittered within half a texel of its centre; nearest, rays within 1 texel.
  float footprintTexels() const { return filter == Filter::Bilinear ? 1.5f : 1.0f; }

  size_t bytes() const {
    return offsets.size() * sizeof(uint32_t) + vertices.size() * sizeof(VisibilityVertex);
  }

  void write(std::ostream& out) const override;
  static std::unique_ptr<DeepShadowMap> read(std::istream& in);
};

}  // namespace lancer::hair
