// Perlin gradient noise in 3D and its fractal sums, for the solid textures (seed 3.6.4,
// docs/textures.md "Solid textures") and the volumes plugin's procedural grids. Written
// for lancer (not taken from a library).
//
// perlin(p): Perlin's gradient noise (1985, with the quintic fade and the edge gradients
// of his 2002 "improved noise"). Each integer lattice point gets a pseudo-random gradient
// g among the 12 cube-edge vectors (+-1,+-1,0), (+-1,0,+-1), (0,+-1,+-1), chosen through a
// permutation of 0..255 that lancer draws once by a Fisher-Yates shuffle keyed by a fixed
// seed (kPermutationSeed) through the SplitMix64 finaliser. Inside a lattice cell the
// eight corner terms g_c . (p - c) are blended trilinearly with the weights
// fade(t) = 6t^5 - 15t^4 + 10t^3 (C2 continuous: the noise is C2 everywhere).
//   - perlin(p) == 0 exactly at every integer point (the only non-zero weight there is the
//     corner's own, and its term g . 0 is 0).
//   - |perlin(p)| <= 1 is guaranteed: the raw blend satisfies
//       |n(p)| <= B(p) = sum_c w_c(p) (the two largest of |p - c|'s components)
//     since max over the 12 gradients of g . d is that sum; a depth-first branch and
//     bound over the unit cell (with |dB/dx_i| <= max fade' + 1 = 2.875) proves
//     max B <= 1.037 (reached near (0.48, 0.645, 0.5), B = 1.03635). The raw value is
//     divided by kRawBound = 1.0375, so |perlin| <= 0.9996 with room for float rounding.
//     The bound is nearly reached: a search of every cell of the period found a raw
//     1.03504 (|perlin| = 0.99763) at (244.5, 92.48, 176.355).
//   - the period is 256 along each axis; the mean over a period is exactly 0 (each lattice
//     point's term integrates to 0 over the eight cells around it, mirror images).
//
// Octave clamping (antialiasing): a sum over octaves i = 0..octaves-1 evaluates octave i
// at frequency f_i = lacunarity^i; given the footprint width w (the pixel footprint's
// length in the noise's own coordinates), octave i keeps the weight
//   octaveWeight(f_i, w) = clamp(1 / (2 w f_i) - 1, 0, 1),
// i.e. full while its feature size 1/f_i >= 4w, nothing once 1/f_i <= 2w (it would alias:
// fewer than two pixels per feature), linear in between. w = 0 keeps every octave.
#pragma once
#include <cstdint>

#include "core/math/vec.h"

namespace lancer::noise {

constexpr uint64_t kPermutationSeed = 0x6c616e6365723336ULL;  // "lancer36"
constexpr float kRawBound = 1.0375f;                          // see above: max |raw| <= 1.037

// Gradient noise in [-1, 1]; with `gradient`, also its exact gradient d perlin / dp.
float perlin(const Vec3f& p);
float perlin(const Vec3f& p, Vec3f& gradient);

// The weight in [0, 1] of a component of frequency f under a footprint of width w (above).
float octaveWeight(float frequency, float footprint);

// sum_{i < octaves} gain^i (the largest |fbm| and the largest turbulence).
float amplitudeSum(int octaves, float gain);

// Fractional Brownian motion: sum_i gain^i * a_i * perlin(lacunarity^i * p + o_i), with a_i
// the octave weight under `footprint` and o_i = i * kOctaveOffset (so that the octaves do
// not all vanish together at the integer points). In [-amplitudeSum, amplitudeSum].
float fbm(const Vec3f& p, int octaves, float lacunarity, float gain, float footprint = 0);

// Turbulence: sum_i gain^i * (a_i |perlin(...)| + (1 - a_i) kMeanAbsPerlin): a faded
// octave is replaced by its mean rather than by 0, so the texture keeps its mean
// brightness under minification. In [0, amplitudeSum].
float turbulence(const Vec3f& p, int octaves, float lacunarity, float gain, float footprint = 0);

// The mean of |perlin| over space, measured over 1e6 random points (tests/cpp/test_noise.cpp
// checks it to 0.005).
constexpr float kMeanAbsPerlin = 0.2156f;
// o_i = i * kOctaveOffset.
constexpr Vec3f kOctaveOffset{0.3719f, 0.6143f, 0.2891f};

}  // namespace lancer::noise
