#include "core/textures/noise.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/sampling/sample_stream.h"

namespace lancer::noise {

namespace {

// The permutation of 0..255, stored twice so that perm[a + b] needs no wrap for a, b < 256.
struct Permutation {
  std::array<uint8_t, 512> perm;
  Permutation() {
    std::array<int, 256> p;
    for (int i = 0; i < 256; ++i) p[i] = i;
    // Fisher-Yates, drawing j uniformly in [0, i] from the seeded SplitMix64 finaliser.
    for (int i = 255; i > 0; --i) {
      uint64_t r = mix64(kPermutationSeed + uint64_t(i) * 0x9e3779b97f4a7c15ULL);
      std::swap(p[i], p[int(r % uint64_t(i + 1))]);
    }
    for (int i = 0; i < 512; ++i) perm[i] = uint8_t(p[i & 255]);
  }
};

const Permutation kPerm;

// The 12 cube-edge gradients, padded to 16 with four of them again (a hash's low 4 bits
// pick one without a modulo); the four repeats sum to zero, so the set stays balanced.
constexpr float kGradients[16][3] = {
    {1, 1, 0}, {-1, 1, 0}, {1, -1, 0}, {-1, -1, 0}, {1, 0, 1}, {-1, 0, 1}, {1, 0, -1}, {-1, 0, -1},
    {0, 1, 1}, {0, -1, 1}, {0, 1, -1}, {0, -1, -1}, {1, 1, 0}, {-1, 1, 0}, {0, -1, 1}, {0, -1, -1}};

inline float fade(float t) {
  return t * t * t * (t * (t * 6 - 15) + 10);
}
inline float fadeDerivative(float t) {
  return 30 * t * t * (t * (t - 2) + 1);
}

// The lattice cell of x (floor) reduced to the period, and the offset in it.
inline void cell(float x, int& i, float& t) {
  float f = std::floor(x);
  // Exact for x >= 0 (Sterbenz); for a small negative x it may round up to 1, which is the
  // same point seen from the next cell (the blend is continuous across cells).
  t = x - f;
  // Floats of magnitude >= 2^31 are multiples of 256 (cell 0 of the period), so clamping
  // to +-2^40 changes no cell and keeps the conversion defined.
  i = int(int64_t(std::clamp(f, -0x1p40f, 0x1p40f)) & 255);
}

inline const float* gradientAt(int x, int y, int z) {
  return kGradients[kPerm.perm[kPerm.perm[kPerm.perm[x] + y] + z] & 15];
}

template <bool kGradient>
float evaluate(const Vec3f& p, Vec3f* gradient) {
  if (!isFinite(p)) {
    if (kGradient) *gradient = Vec3f(0.f);
    return 0;
  }
  int X, Y, Z;
  float x, y, z;
  cell(p.x, X, x);
  cell(p.y, Y, y);
  cell(p.z, Z, z);
  // The corner terms n_ijk = g_ijk . (x - i, y - j, z - k).
  float n[8];
  const float* g[8];
  for (int c = 0; c < 8; ++c) {
    int i = c & 1, j = (c >> 1) & 1, k = (c >> 2) & 1;
    g[c] = gradientAt(X + i, Y + j, Z + k);
    n[c] = g[c][0] * (x - float(i)) + g[c][1] * (y - float(j)) + g[c][2] * (z - float(k));
  }
  float u = fade(x), v = fade(y), w = fade(z);
  // The trilinear blend as a polynomial in (u, v, w): n = k0 + k1 u + k2 v + k3 w + k4 uv
  // + k5 uw + k6 vw + k7 uvw (corner index c = i + 2j + 4k).
  float k0 = n[0], k1 = n[1] - n[0], k2 = n[2] - n[0], k3 = n[4] - n[0];
  float k4 = n[0] - n[1] - n[2] + n[3];
  float k5 = n[0] - n[1] - n[4] + n[5];
  float k6 = n[0] - n[2] - n[4] + n[6];
  float k7 = -n[0] + n[1] + n[2] - n[3] + n[4] - n[5] - n[6] + n[7];
  float value = k0 + k1 * u + k2 * v + k3 * w + k4 * u * v + k5 * u * w + k6 * v * w + k7 * u * v * w;
  if (kGradient) {
    // d/dx of the weights (through the fade) plus the blend of the gradients themselves.
    Vec3f blend(0.f);
    for (int c = 0; c < 8; ++c) {
      int i = c & 1, j = (c >> 1) & 1, k = (c >> 2) & 1;
      float weight = (i ? u : 1 - u) * (j ? v : 1 - v) * (k ? w : 1 - w);
      blend += Vec3f(g[c][0], g[c][1], g[c][2]) * weight;
    }
    Vec3f d{fadeDerivative(x) * (k1 + k4 * v + k5 * w + k7 * v * w),
            fadeDerivative(y) * (k2 + k4 * u + k6 * w + k7 * u * w),
            fadeDerivative(z) * (k3 + k5 * u + k6 * v + k7 * u * v)};
    *gradient = (d + blend) * (1.0f / kRawBound);
  }
  return value * (1.0f / kRawBound);
}

}  // namespace

float perlin(const Vec3f& p) {
  return evaluate<false>(p, nullptr);
}
float perlin(const Vec3f& p, Vec3f& gradient) {
  return evaluate<true>(p, &gradient);
}

float octaveWeight(float frequency, float footprint) {
  if (!(footprint > 0)) return 1;
  return std::clamp(1.0f / (2 * footprint * frequency) - 1.0f, 0.0f, 1.0f);
}

float amplitudeSum(int octaves, float gain) {
  float sum = 0, amplitude = 1;
  for (int i = 0; i < octaves; ++i, amplitude *= gain) sum += amplitude;
  return sum;
}

float fbm(const Vec3f& p, int octaves, float lacunarity, float gain, float footprint) {
  float sum = 0, amplitude = 1, frequency = 1;
  for (int i = 0; i < octaves; ++i, amplitude *= gain, frequency *= lacunarity) {
    float a = octaveWeight(frequency, footprint);
    if (a == 0) break;  // the frequencies only grow (lacunarity > 1)
    sum += amplitude * a * perlin(p * frequency + kOctaveOffset * float(i));
  }
  return sum;
}

float turbulence(const Vec3f& p, int octaves, float lacunarity, float gain, float footprint) {
  float sum = 0, amplitude = 1, frequency = 1;
  for (int i = 0; i < octaves; ++i, amplitude *= gain, frequency *= lacunarity) {
    float a = octaveWeight(frequency, footprint);
    float octave = a > 0 ? a * std::abs(perlin(p * frequency + kOctaveOffset * float(i))) : 0.0f;
    sum += amplitude * (octave + (1 - a) * kMeanAbsPerlin);
  }
  return sum;
}

}  // namespace lancer::noise
