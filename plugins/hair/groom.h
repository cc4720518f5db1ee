// Grooming after STYLER (Daldegan et al. 1993, seed 3.7.4.2): strands grown from the
// triangles of a mesh, by density, each with a length, an orientation, a deviation from a
// direction, curl or waves, and random variation per strand and per triangle. A style
// ("straight", "wavy", "curly", "fur", "beard", "moustache") only sets the defaults of
// the same parameters, so one parameter set gives the seed's Figure 3.7-9 variants.
// Deterministic for a seed, whatever the thread count: strand k draws its numbers from
// SampleStream(seed, k, 0), triangle t from SampleStream(seed, t, 1).
//
// Growth of one strand of length L in n segments, from its root p0 on a triangle of
// (interpolated) normal N:
//   g0 = normalize((1 - lean) N + lean D), D the unit `direction` (default -y), then
//        turned by a random angle in the cap of half-angle `deviation` around it;
//   the centre line steps L/n along g, and g bends towards D by `droop` / n per step
//        (gravity: a droop of 1 turns a horizontal strand about 45 degrees by its tip);
//   points are the centre line plus, at arc length s (s/L = f):
//        waves  A sin(2 pi F s + phase) a,                    a random unit normal to g0
//        curls  R (cos(2 pi T s + phase) a + sin(...) b),      b = g0 x a
//   each scaled by min(1, 4 f) so that the root stays on the surface.
// L = length (1 + length_variation (2u - 1)) (1 + triangle_variation (2v - 1)), the
// triangle's v shared by its strands, which also share a turn of up to
// triangle_variation x 30 degrees of their g0 (the seed: "a random length, orientation
// and position can be assigned to each triangle").
#pragma once
#include <string>

#include "plugins/hair/strands.h"

namespace lancer {
class Params;
class BuildContext;
class Shape;
}  // namespace lancer

namespace lancer::hair {

// Reads a "groom" dict (documented in hair_shape.cpp) and grows its strands. The surface is
// built through the context (any object dict whose shape is a triangle mesh).
Strands growGroom(const Params& groom, BuildContext& context, std::string* description);

}  // namespace lancer::hair
