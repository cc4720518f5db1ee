// The hemicube (Cohen and Greenberg 1985; seed 3.5.2): form factors from a differential
// area dA at p, normal n, to every polygon of a scene, by rasterizing the polygons with a
// z-buffer onto the five faces of a half cube of side 2 centred on p. Each cell q of a
// face carries a delta form factor, and a polygon's form factor is the sum over the cells
// where it is the nearest:
//   top face (z = 1):       dF_q = dA / (pi (x^2 + y^2 + 1)^2)
//   side face (e.g. y = 1): dF_q = z dA / (pi (x^2 + z^2 + 1)^2),   0 < z <= 1
// with dA the cell's area ((2 / resolution)^2). The seed writes them without the 1/pi.
// lancer keeps the 1/pi and then divides every delta factor by their discrete sum, so
// that the cells of one hemicube add up to exactly 1: a closed scene's row then sums to 1
// up to rounding, whatever the resolution (docs/radiosity.md).
#pragma once
#include <cstdint>
#include <vector>

#include "core/math/vec.h"

namespace lancer::radiosity {

// A planar convex polygon of 3 or 4 vertices. id >= 0 receives form factor; id < 0 only
// hides what lies behind it (an occluder that is not part of the solution). A one-sided
// polygon sends light only from its front (the side its winding's right-hand normal points
// to): seen from behind, it hides what lies behind it and receives nothing.
struct HemicubePolygon {
  Vec3f v[4];
  int count = 4;
  int id = -1;
  bool oneSided = false;
};

class Hemicube {
 public:
  // resolution: cells a side of the top face (even, >= 2); the side faces are
  // resolution x resolution / 2.
  explicit Hemicube(int resolution);
  int resolution() const { return resolution_; }

  // Adds to factors[id] the form factor from (p, n) to each polygon with id >= 0
  // (factors must be sized above the largest id; it is not cleared). Polygons, or their
  // parts, closer to the base plane than nearDistance (scene units, > 0) are clipped away,
  // so that the polygon dA lies on is not seen. `up` is any unit vector not parallel to n;
  // it fixes the cube's rotation about n. Not thread-safe: one Hemicube per thread (it
  // owns its z-buffer).
  void formFactors(const Vec3f& p, const Vec3f& n, const Vec3f& up,
                   const std::vector<HemicubePolygon>& polygons, float nearDistance,
                   std::vector<float>& factors);

  // The normalised delta form factor of a cell (face 0 = top, 1..4 = sides), for tests.
  float cellFactor(int face, int x, int y) const;

 private:
  // A polygon in the cube's frame (x along t, y along b, z along n, origin p) with its
  // plane normal . q = offset; count 0 when no face can see it.
  struct LocalPolygon {
    Vec3f v[4];
    Vec3f normal;
    float offset;
    int count;
    int id;
  };
  // Draws local_ into face (0 = top, 1..4 = sides) and adds the cells to their owners.
  void drawFace(int face, float nearDistance, std::vector<float>& factors);

  int resolution_;
  std::vector<float> topFactors_, sideFactors_;  // normalised, per cell
  std::vector<float> depth_;                     // per cell of the face being drawn
  std::vector<int> owner_;
  std::vector<LocalPolygon> local_;  // this call's polygons (kept between calls for its memory)
};

}  // namespace lancer::radiosity
