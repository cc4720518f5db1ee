// Strands: hair as polylines of points, before they become curves. The `.hair` and
// `.strands` readers (strand_files.h) and the groom (groom.h) make them; the shape `hair`
// (hair_shape.cpp) turns them into Embree curves of the basis a scene asks for.
#pragma once
#include <cstdint>
#include <vector>

#include "core/math/vec.h"

namespace lancer::hair {

struct Strands {
  // counts[s] points of strand s, consecutive in `points` (each strand has >= 2).
  std::vector<uint32_t> counts;
  std::vector<Vec3f> points;
  // Per point; empty when the source has none (the shape's radius keys apply).
  std::vector<float> radii;
  std::vector<Color> colors;
  std::vector<float> transparency;
  // What a file gives for every point when it has no array (the `.hair` header's
  // defaults); radius 0 and hasDefaultColor false when it gives none.
  float defaultRadius = 0;
  float defaultTransparency = 0;
  Color defaultColor;
  bool hasDefaultColor = false;

  size_t strandCount() const { return counts.size(); }
  // The bytes these arrays take (for the scene's memory budget).
  uint64_t bytes() const {
    return counts.size() * sizeof(uint32_t) + points.size() * sizeof(Vec3f) + radii.size() * sizeof(float) +
           colors.size() * sizeof(Color) + transparency.size() * sizeof(float);
  }
};

}  // namespace lancer::hair
