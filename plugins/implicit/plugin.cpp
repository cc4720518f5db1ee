// The implicit plugin: surfaces F(x, y, z) = 0 by sphere tracing.
#include "core/plugin/registry.h"

LANCER_PLUGIN()
