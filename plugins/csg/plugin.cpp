// The csg plugin: constructive solid geometry over any closed shape (csg.cpp, roth.h).
#include "core/plugin/registry.h"

LANCER_PLUGIN()
