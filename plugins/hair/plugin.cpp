// The hair plugin: strands as Embree's native curves (shape "hair", from Cem Yuksel's
// `.hair` files, lancer's own `.strands` files or a groom over a mesh), the seed's
// Kajiya-Kay/LeBlanc shading (material "kajiya_kay", seed 3.7.4), the energy-conserving
// fibre model of Chiang et al. 2016 (material "hair"), and deep shadow maps (Lokovic and
// Veach 2000) for lights that ask for them. docs/hair.md is the user documentation.
#include "core/plugin/registry.h"

LANCER_PLUGIN()
