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
//               at the grid position: uint32 compression flags, then the grid's metadata,
//               then its transform, topology and buffers (followed for float grids: see
//               walkFloatGridData in vdb_structure.cpp).
// With grid offsets the next descriptor is at the end position; without them (a stream,
// whose descriptors' positions are 0) it follows the grid's data, so the walk goes on only
// past grids whose data it follows.
// Files of other versions are refused (OpenVDB would read them unchecked).
//
// OpenVDB's io::Stream reads a file front to back and ignores the offsets, so a corrupt
// grid could make it read its next descriptor from bytes the walk never saw (fuzz_vdb: a
// name length of 2 GB, filled). The reader therefore hands OpenVDB one grid at a time,
// cut out where the walk found it (vdbGridFile), and only the float grids a scene asks for.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace lancer {

struct VdbLayout {
  struct Grid {
    std::string name, type, instanceParent;
    size_t begin = 0;      // its descriptor
    size_t offsetsAt = 0;  // its three int64 positions
    size_t end = 0;        // its end: its end position, or where its walked data ends
    bool walked = false;   // a float grid whose data the walk followed to its end
    // What its type holds ("float", "vec3s"; the type name itself if not a tree).
    std::string valueType() const;
  };
  std::string problem;   // "" when the structure holds together
  bool indexed = false;  // grid offsets
  std::vector<Grid> grids;
  // A stream's grid that the walk could not step over (not a float grid): the grids after
  // it are not listed.
  std::string unknownAfter;
};

// The walk. `problem` says what does not hold together ("grid 'density''s metadata: a
// name of 2147483647 bytes where 110000 remain").
VdbLayout walkVdbStructure(const std::string& bytes);

// The walk's problem, and the grid names it saw.
std::string vdbStructureProblem(const std::string& bytes, std::vector<std::string>* gridNames = nullptr);

// A file of one grid: the header, no file metadata, and `grid`'s descriptor and data
// [begin, end) (in an indexed file, with its positions moved to the new place).
std::string vdbGridFile(const std::string& bytes, const VdbLayout::Grid& grid, bool indexed);

}  // namespace lancer
