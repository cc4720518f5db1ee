// The radiosity plugin (seed 3.5): the pass "radiosity" meshes the diffuse surfaces into
// patches and elements, computes form factors by the hemicube or by ray casting, solves by
// Gauss-Seidel, progressive refinement or hierarchical radiosity, and bakes the result per
// vertex or into light maps; the integrator "radiosity" shows the bake under Whitted's ray
// tree. docs/radiosity.md is the user documentation.
#include "core/plugin/registry.h"

LANCER_PLUGIN()
