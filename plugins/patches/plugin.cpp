// The patches plugin: bicubic Bezier patches ("bezier_patch"), intersected by Whitted's
// recursive bounding spheres and a Newton refinement.
#include "core/plugin/registry.h"

LANCER_PLUGIN()
