// Texture coordinates of a shading point: the surface's own (u,v), or a projection for
// objects without one. Each gives the point's (u,v) and the footprint of a pixel in
// (u,v), differentiated along the query's dp/dx and dp/dy.
//
//   "mapping": {"type": "uv" | "planar" | "spherical" | "cylindrical" | "box",
//               "transform": [...], "space": "object" | "world"}
//
// The transform places the projection in the mapping space (the scene's transform list,
// applied to the projection as to an object): a point is projected at
// inverse(transform)(p). With x, y, z those coordinates:
//   planar       u = x, v = y
//   spherical    u = azimuth about +y from +x towards -z, in [0,1); v = polar angle from
//                -y (0) to +y (1): the sphere's own (u,v)
//   cylindrical  u as spherical, v = y
//   box          the face of the normal's dominant axis (ties: x, then y, then z), planar
//                on it, upright when seen from outside the unit cube [0,1]^3:
//                +x (1-z, y), -x (z, y), +y (x, 1-z), -y (x, z), +z (x, y), -z (1-x, y)
// The azimuth's derivative is taken analytically, so a footprint that straddles the
// seam at u = 0 stays small (the lookup wraps).
#pragma once
#include "core/math/transform.h"
#include "core/textures/texture.h"

namespace lancer {
class Params;
}

namespace lancer::textures {

struct MappedUv {
  Vec2f uv;
  float dudx = 0, dvdx = 0, dudy = 0, dvdy = 0;
};

class Projection {
 public:
  enum class Kind { Uv, Planar, Spherical, Cylindrical, Box };

  Projection() = default;
  // The "mapping" key of params; absent: the surface's (u,v).
  static Projection read(const Params& params, const std::string& key);

  MappedUv map(const TextureQuery& q) const;
  Kind kind() const { return kind_; }

 private:
  Kind kind_ = Kind::Uv;
  bool world_ = false;
  // Mapping space from object (or world) space: points, vectors and normals.
  float point_[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  Linear3 vector_, normal_;
};

}  // namespace lancer::textures
