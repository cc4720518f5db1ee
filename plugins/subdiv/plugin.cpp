// The subdiv plugin: Catmull-Clark subdivision surfaces ("subdiv") refined with OpenSubdiv
// (uniform levels with Far, adaptive limit-surface tessellation with Bfr) into triangles.
#include "core/plugin/registry.h"

LANCER_PLUGIN()
