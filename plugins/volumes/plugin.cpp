// The volumes plugin: heterogeneous media from OpenVDB grids (medium "vdb"), their
// majorant grids, delta, ratio and residual ratio tracking against them, a fixed-step ray
// marcher as the biased baseline, blackbody emission for fire, and Reeves particle
// systems (medium "particles"). docs/volumes.md is the user documentation.
#include "core/plugin/registry.h"

LANCER_PLUGIN()
