// The lsystem plugin: plants from the seed's section 3.7.3. Fractal trees from an initiator
// and a generator (shape "tree"), bracketed, stochastic and parametric OL-systems and
// timed tDOL-systems drawn by a 3D turtle (shape "lsystem"); repeated branches are built
// once and placed (plant_shape.h). docs/lsystem.md is the user documentation.
#include "core/plugin/registry.h"

LANCER_PLUGIN()
