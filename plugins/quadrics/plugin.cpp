// The quadrics plugin: the seed's quadric surfaces (3.4.2.8) as "quadric" and planar
// n-gons (3.4.2.4) as "polygon", both Embree user geometry solved in double precision.
#include "core/plugin/registry.h"

LANCER_PLUGIN()
