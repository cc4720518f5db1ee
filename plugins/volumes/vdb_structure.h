// A walk over the structure of an OpenVDB file before OpenVDB reads it: the header, the
// file's metadata, the grid descriptors and each grid's metadata, checking that every
// length, count and offset fits in the bytes that follow.
//
// Why: OpenVDB 10 reads a string or a metadata value by allocating the length the file
// states, then reading into it. A corrupt length (32 bits: up to 4 GB) is allocated before
// the read finds the file too short, outside lancer's memory budget (fuzz_vdb found one in
// three minutes: 1.7 GB for one flipped metadata length). This walk refuses such a file
// with one line instead, and lets OpenVDB read every file it accepts.
//
// The layout (OpenVDB's io::Archive, file versions 222 to 224, as OpenVDB 7 to 11 write
// them; integers little-endian):
//   int64 magic 0x56444220, uint32 file version, uint32 library major and minor,
//   char hasGridOffsets, char[36] UUID;
//   metadata:   uint32 count, then per entry: string name, string type, uint32 size and
//               that many bytes (a string is a uint32 length and that many bytes);
//   uint32 grid count, then per grid its descriptor: string name, string type, string
//               instance parent, and with grid offsets int64 grid, block and end positions;
//               at the grid position: uint32 compression flags, then the grid's metadata.
// With grid offsets the next descriptor is at the end position; without them (a stream)
// the grid's data follows its metadata unindexed, so the walk stops after the first grid.
// Files of other versions are left to OpenVDB.
#pragma once
#include <string>
#include <vector>

namespace lancer {

// "" when the structure holds together; else what does not ("grid 'density''s metadata:
// a name of 2147483647 bytes where 110000 remain"). gridNames, if given, gets the names of
// the grids the walk saw.
std::string vdbStructureProblem(const std::string& bytes, std::vector<std::string>* gridNames = nullptr);

}  // namespace lancer
