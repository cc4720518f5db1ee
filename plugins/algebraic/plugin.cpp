// The algebraic plugin: polynomial surfaces ("algebraic", "torus") solved in double.
#include "core/plugin/registry.h"

LANCER_PLUGIN()
