// Strand files: Cem Yuksel's `.hair` format and lancer's own `.strands`, on the bytes of
// a file. Both are little-endian binaries; every count is checked against the file's
// size before anything is allocated, so a corrupt header cannot ask for gigabytes.
//
// `.hair` (http://www.cemyuksel.com/research/hairmodels/): a 128-byte header
//   char[4] "HAIR", uint32 strands, uint32 points, uint32 flags, uint32 default segments,
//   float default thickness, float default transparency, float[3] default colour,
//   char[88] information
// then the arrays that flags bits 0-4 announce, in bit order:
//   bit 0 segments      uint16 per strand (else every strand has the default segments)
//   bit 1 points        3 x float32 per point (required)
//   bit 2 thickness     float32 per point (a diameter; else the default thickness)
//   bit 3 transparency  float32 per point (else the default transparency)
//   bit 4 colour        3 x float32 per point (else the default colour)
// A strand of s segments has s + 1 points; the segments must add up to the point count.
//
// `.strands`, lancer's own (simple to write from any tool that writes
// floats): an 8-byte magic "LSTRAND1", uint32 strands, uint32 points, uint32 flags, then
//   uint32 points per strand (each >= 2), 3 x float32 per point,
//   flags bit 0: float32 radius per point,  bit 1: 3 x float32 colour per point.
// It differs from `.hair` where `.hair` is awkward: counts of points rather than of
// segments (no 65,535 limit), radii rather than diameters, no fixed-size text block.
#pragma once
#include <string>
#include <string_view>

#include "plugins/hair/strands.h"

namespace lancer::hair {

// Errors are lancer::Error("name: message"), one line.
Strands readHairFile(std::string_view bytes, const std::string& name);
Strands readStrandsFile(std::string_view bytes, const std::string& name);
// By extension (.hair or .strands, any case).
Strands loadStrandFile(const std::string& path, const std::string& name);

}  // namespace lancer::hair
