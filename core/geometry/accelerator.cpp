#include "core/geometry/accelerator.h"

namespace lancer {

void Accelerator::intersectPacket(const Ray* rays, int count, RayHit* hits, bool* found) const {
  for (int k = 0; k < count; ++k) found[k] = isValidRay(rays[k]) && intersect(rays[k], hits[k]);
}

}  // namespace lancer
