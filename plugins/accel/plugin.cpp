// The accel plugin: the seed's acceleration structures (section 3.4.4) as accelerators
// that a scene chooses instead of Embree: "bvh" (binned SAH, boxes or Kajiya's slabs,
// 2 or 4 wide), "octree" (Glassner's, with his traversal or Revelles'), "grid" (uniform,
// 3DDA). See docs/accelerators.md.
#include "core/plugin/registry.h"

LANCER_PLUGIN()
