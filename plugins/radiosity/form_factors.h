// Form factors between elements by ray casting (after Wallace, Elmquist and Haines 1989),
// and by the hemicube (hemicube.h) for whole rows.
//
// The form factor from element i to element j is
//   F_ij = 1/A_i  Int_Ai  F(dA_x -> A_j) V(x, A_j) dA_x,
// the mean over i of the point-to-polygon factor seen from x, which lancer takes in closed
// form (Lambert's contour integral over j's edges, clipped to x's tangent plane):
//   F(dA_x -> A_j) = 1/(2 pi) Sum_edges gamma_k n_x . (R_k x R_k+1) / |R_k x R_k+1|.
// The mean is estimated from n points x_k stratified over i (weighted by their area
// density), and the visibility V by one Embree shadow ray per x_k to a stratified point y_k
// of j (objects with casts_shadows), as Wallace, Elmquist and Haines (1989) cast rays
// between a receiver's points and samples of the source:
//   F_ij ~ 1/n Sum_k F(dA_xk -> A_j) V(x_k, y_k).
// The closed form keeps the estimate exact without occluders and finite for elements that
// touch: the point-to-point kernel cos cos / (pi r^2) has no finite variance near a shared
// edge, and Wallace's disc approximation of it underestimates there (-6% for two squares
// that share an edge at 16k samples: measured before lancer took the closed form).
#pragma once
#include <atomic>
#include <cstdint>
#include <vector>

#include "plugins/radiosity/hemicube.h"
#include "plugins/radiosity/patches.h"

namespace lancer {
struct Scene;
}

namespace lancer::radiosity {

// Whether the segment between two surface points is free (their normals orient the
// offsets that keep the ray off both surfaces).
class Visibility {
 public:
  virtual ~Visibility() = default;
  virtual bool visible(const Vec3f& x, const Vec3f& nx, const Vec3f& y, const Vec3f& ny) const = 0;
};

class NoOcclusion final : public Visibility {
 public:
  bool visible(const Vec3f&, const Vec3f&, const Vec3f&, const Vec3f&) const override { return true; }
};

// Embree's occlusion test through the scene's accelerator; counts the rays.
class SceneVisibility final : public Visibility {
 public:
  explicit SceneVisibility(const Scene& scene) : scene_(scene) {}
  bool visible(const Vec3f& x, const Vec3f& nx, const Vec3f& y, const Vec3f& ny) const override;
  uint64_t rays() const { return rays_.load(); }

 private:
  const Scene& scene_;
  mutable std::atomic<uint64_t> rays_{0};
};

// A point of element e at (u, v) in [0,1)^2 of its own rectangle, and the weight that
// makes uniform (u, v) samples uniform by area: J(s, t) (s1 - s0)(t1 - t0) / A_e.
struct ElementPoint {
  Vec3f p;
  float weight;
};
ElementPoint pointOn(const Mesh& mesh, const Element& e, float u, float v);

// Whether any part of j can lie in front of i and i in front of j (a cheap cull on the
// corners): pairs that fail it exchange nothing.
bool facing(const Mesh& mesh, const Element& i, const Element& j);

// F_ij by the estimator above with `samples` point pairs; `seed` decorrelates pairs.
// The closed form of the unoccluded point-to-polygon factor (x on a plane of normal n).
// visibleCentre (optional) receives the centre of the part in front of x's plane.
float pointToPolygon(const Vec3f& x, const Vec3f& n, const Vec3f* v, int count,
                     Vec3f* visibleCentre = nullptr);
float formFactor(const Mesh& mesh, uint32_t i, uint32_t j, int samples, uint64_t seed, const Visibility& vis);

// A cheap estimate of F_ij without visibility, from i's centre to a disc of j's area at
// j's centre (the refinement oracle of the hierarchical solver). Elements that straddle
// each other's planes count as facing fully, so that they get refined.
float formFactorEstimate(const Mesh& mesh, const Element& i, const Element& j);

// The polygons a hemicube rasterizes: the leaves (id = their index in `leaves`) and the
// occluders (id -1).
std::vector<HemicubePolygon> hemicubePolygons(const Mesh& mesh, const std::vector<uint32_t>& leaves);

}  // namespace lancer::radiosity
