// The textures plugin: procedural and image textures, loaded only by scenes
// that name one of its types.
#include "core/plugin/registry.h"

LANCER_PLUGIN()
