// A Reeves particle system (Reeves 1983; the seed's 3.7.2): its specification and its
// deterministic simulation up to a frame. The `particles` medium (particles_medium.cpp)
// reads the specification from the scene and renders the frame's particles; the keys and
// the law are documented there and in docs/particles.md.
//
// The law, per frame f (frames are the unit of time; every rate is per frame):
//   births  NP_f = MP_f + RANDOM VP_f, MP_f = MP_f0 + dMP (f - f0), RANDOM uniform on
//           [-1, 1]; or per screen area, NP_f = (MP_sf + RANDOM VP_sf) S with S the screen
//           area (pixels) of the generation shape's bounding sphere. The real NP_f is
//           clamped at 0 and rounded stochastically (floor(NP_f + U), U uniform on [0, 1)),
//           so E[N] = E[NP_f] exactly and Var[N] = VP_f^2 / 3 + 1/6 when VP_f spans many
//           integers (the rounding's own variance, E[frac (1 - frac)] = 1/6, is added).
//   birth   each attribute is mean + RANDOM variation (one RANDOM per attribute; a colour's
//           three channels share it, as COL = M_COL + RANDOM V_COL). Position and direction
//           come from the generation shape (Fig 3.7-1): a sphere (uniform in the ball,
//           moving outward from the centre), a circle or a rectangle (uniform on it, moving
//           in a direction uniform in the cone of half-angle `ejection_angle` about its normal).
//   life    a particle born at frame g with lifetime L (frames) is shown at frames g, g+1,
//           ... while L - (k - g) > 0: its lifetime is decremented each frame and it dies
//           when it reaches 0. From one frame to the next (explicit Euler, so the motion
//           between frames k and k + 1 is exactly p_k + s v_k, s in [0, 1]):
//             p += v;  v += gravity + drag (wind - v);
//             size += size.rate; colour += colour.rate; transparency += transparency.rate
//           and the values used are clamped (size, colour >= 0, transparency in [0, 1]).
//
// Determinism: every random number is a hash of (seed, birth frame, particle index,
// dimension) (a counter-based generator), so a particle's whole life follows from its
// birth frame and index: frame f is the same whether simulated alone or in a sequence.
// Only the frames that can hold a live particle at f are visited (births from
// f - ceil(max lifetime) to f), never a frame after f.
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/math/vec.h"

namespace lancer {

class Params;
class BuildContext;

namespace particles {

enum class EmitterShape { Sphere, Circle, Rectangle };

struct Emitter {
  EmitterShape shape = EmitterShape::Sphere;
  Vec3f center{0, 0, 0};
  float radius = 0;               // sphere, circle
  float width = 0, height = 0;    // rectangle: edges along u and v
  Vec3f normal{0, 1, 0};          // circle, rectangle: the ejection axis
  Vec3f u{1, 0, 0}, v{0, 0, -1};  // an orthonormal frame with normal (rectangle's edges)
  float ejectionAngle = 0;        // degrees, half-angle of the cone about normal
  float boundingRadius() const;   // of the shape, about center
};

// mean + RANDOM variation at birth, then + rate each frame.
struct Attribute {
  float mean = 0, variation = 0, rate = 0;
};
struct ColorAttribute {
  Color mean{1.f}, variation{0.f}, rate{0.f};
};

struct Births {
  double mean = 0, variation = 0, rate = 0;  // MP_f0, VP_f, dMP (per pixel of S when perScreenArea)
  int referenceFrame = 0;                    // f0
  bool perScreenArea = false;
  int first = 0, last = -1;  // frames with births; last < 0: no end
};

struct Spec {
  uint64_t seed = 0;
  Emitter emitter;
  Births births;
  Attribute speed, size, transparency, lifetime;
  ColorAttribute color;
  Vec3f gravity{0, 0, 0}, wind{0, 0, 0};
  float drag = 0;
  float maxLifetime() const { return lifetime.mean + std::abs(lifetime.variation); }
};

// Reads the keys of the `particles` medium that make the system (seed, emitter, birth,
// speed, size, colour, transparency, lifetime, forces), marking them read.
Spec readSpec(const Params& params);

struct Particle {
  Vec3f position, velocity;
  Color color;
  float size = 0, transparency = 0;
  float lifetime = 0;  // frames left (> 0 for every particle of a frame)
  int birthFrame = 0;
  uint32_t index = 0;  // among the particles born at birthFrame
  float opacity() const { return 1 - transparency; }
};

struct Frame {
  int frame = 0;
  std::vector<Particle> particles;  // by birth frame, then index
  int64_t simulatedBirths = 0;      // particles drawn (alive or not) to make this frame
};

// RANDOM: uniform on [-1, 1), from the hash of (seed, frame, index, dimension).
double random(uint64_t seed, int64_t frame, uint64_t index, uint32_t dimension);

// The number of particles born at `frame` (0 outside births.first..last); screenArea is S,
// in pixels, used when births.perScreenArea.
int64_t birthCount(const Spec& spec, int frame, double screenArea);

// The particle born at `birthFrame` with `index`, advanced to `frame` (>= birthFrame); false
// when it is dead by then.
bool particleAt(const Spec& spec, int birthFrame, uint32_t index, int frame, Particle& out);

// The particles alive at `frame`, in a deterministic order whatever the thread count.
// `reserve(count)` is called with the number alive before they are allocated (memory budgets).
template <typename Reserve>
Frame simulate(const Spec& spec, int frame, double screenArea, Reserve&& reserve);
Frame simulate(const Spec& spec, int frame, double screenArea);

// Internals of simulate(), for the template above: the births of the frames that can hold
// a live particle, in chunks of kChunk indices with the number alive in each.
constexpr int64_t kChunk = 4096;
struct BirthWindow {
  int frame = 0, first = 0;
  std::vector<int64_t> counts;       // births at first + i
  std::vector<int64_t> chunkFirst;   // per birth frame: its first chunk
  std::vector<int64_t> chunkLiving;  // alive at the frame, per chunk
  int64_t births = 0, living = 0;
};
// An Error when the frames hold more than 2^32 births between them.
BirthWindow birthWindow(const Spec& spec, int frame, double screenArea);
void fillFrame(const Spec& spec, const BirthWindow& window, Frame& out);

template <typename Reserve>
Frame simulate(const Spec& spec, int frame, double screenArea, Reserve&& reserve) {
  BirthWindow window = birthWindow(spec, frame, screenArea);
  reserve(window.living);
  Frame out;
  out.frame = frame;
  out.simulatedBirths = window.births;
  fillFrame(spec, window, out);
  return out;
}
inline Frame simulate(const Spec& spec, int frame, double screenArea) {
  return simulate(spec, frame, screenArea, [](int64_t) {});
}

}  // namespace particles
}  // namespace lancer
