// Owen-scrambled Sobol points in two dimensions, the building block of the "zsobol" sampler.
//
// Sobol's sequence in base 2: the value of index i in dimension d is the XOR of the
// columns C_d[k] of d's generator matrix for every bit k set in i, read as a binary
// fraction. Dimension 0's matrix is the identity (the van der Corput sequence: i's bits
// mirrored about the binary point); dimension 1's comes from the primitive polynomial
// x + 1 with m_1 = 1, so that its columns follow v_1 = 1/2, v_k = v_{k-1} XOR v_{k-1}/2.
// Together the two form a (0, 2)-sequence: every aligned block of 2^m consecutive indices
// puts exactly one point in each of the 2^m elementary intervals of area 2^-m (the
// rectangles 2^-a x 2^-b, a + b = m, on the dyadic grid).
//
// Owen scrambling (Owen 1995) randomly permutes, at each level of that grid, the two
// halves of every interval, which keeps the net property and makes each point uniform
// on [0, 1)^2 (so estimates stay unbiased) while the error of smooth integrands falls
// faster than with stratification alone. owenScramble() is the hash-based form of Laine and
// Karras (2011): on the bit-reversed value, a permutation in which each bit depends
// only on the bits below it, i.e. on the more significant bits of the original value:
// a nested scramble. Its multipliers are those of Vegdahl's improved hash (2021).
#pragma once
#include <array>
#include <cstdint>

namespace lancer::sobol {

// The bits of each byte in reverse order.
inline constexpr std::array<uint8_t, 256> kReversedBytes = [] {
  std::array<uint8_t, 256> t{};
  for (int b = 0; b < 256; ++b)
    for (int k = 0; k < 8; ++k)
      if (b & (1 << k)) t[size_t(b)] |= uint8_t(0x80 >> k);
  return t;
}();

inline uint32_t reverseBits(uint32_t v) {
  return (uint32_t(kReversedBytes[v & 0xff]) << 24) | (uint32_t(kReversedBytes[(v >> 8) & 0xff]) << 16) |
         (uint32_t(kReversedBytes[(v >> 16) & 0xff]) << 8) | kReversedBytes[v >> 24];
}

// The generator matrices are kept bit-reversed (bit 0 = 1/2): the Owen scramble below works
// on reversed values, so a point is reversed once, at the end.
// Dimension 1's columns, reversed (column k for index bit k), and their XORs for every
// value of each byte of the index: byteColumns[j][b] is the sum of the columns of b's bits
// shifted to byte j. A point is then four lookups instead of a loop over the index's bits.
struct SecondDimensionTables {
  std::array<uint32_t, 32> columns{};
  std::array<std::array<uint32_t, 256>, 4> byteColumns{};
};
inline constexpr SecondDimensionTables kSecondDimension = [] {
  SecondDimensionTables t{};
  uint32_t v = 1;  // v_1 = 1/2, reversed
  for (int k = 0; k < 32; ++k, v ^= v << 1) t.columns[size_t(k)] = v;
  for (int j = 0; j < 4; ++j)
    for (int b = 0; b < 256; ++b)
      for (int k = 0; k < 8; ++k)
        if (b & (1 << k)) t.byteColumns[size_t(j)][size_t(b)] ^= t.columns[size_t(8 * j + k)];
  return t;
}();

// The unscrambled 32-bit fractions of index i in dimensions 0 and 1, bit-reversed (dimension
// 0 reversed is i itself).
inline uint32_t firstDimensionReversed(uint32_t i) {
  return i;
}
inline uint32_t secondDimensionReversed(uint32_t i) {
  const auto& t = kSecondDimension.byteColumns;
  return t[0][i & 0xff] ^ t[1][(i >> 8) & 0xff] ^ t[2][(i >> 16) & 0xff] ^ t[3][i >> 24];
}

// A bit-reversed fraction, Owen-scrambled with `seed`; returns the scrambled fraction the
// right way round.
inline uint32_t owenScrambleReversed(uint32_t v, uint32_t seed) {
  v ^= v * 0x3d20adeau;
  v += seed;
  v *= (seed >> 16) | 1u;
  v ^= v * 0x05526c56u;
  v ^= v * 0x53a22864u;
  return reverseBits(v);
}

// A 32-bit fraction as a float in [0, 1), truncated to the float's 24 bits (rounding could reach 1).
inline float toUnit(uint32_t v) {
  return float(v >> 8) * 0x1p-24f;
}

}  // namespace lancer::sobol
