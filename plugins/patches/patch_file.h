// The Newell tea-set patch file: bicubic Bezier patches as indices into a vertex list.
//
//     32                                    number of patches
//     1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16    16 one-based vertex indices per patch,
//     ...                                       row by row (u along a row, rows in v)
//     306                                   number of vertices
//     1.4,0.0,2.4                           x,y,z per vertex
//     ...
//
// Values on a line are separated by commas (spaces around them are allowed); blank lines
// and lines starting with '#' are skipped. Errors read "FILE:LINE: message", one line.
#pragma once
#include <string>
#include <vector>

#include "plugins/patches/bezier.h"

namespace lancer {

// Parses the text of a patch file; displayName is how the file is named in messages.
std::vector<bezier::Patch> parsePatchText(const std::string& text, const std::string& displayName);
// Reads and parses a file ("FILE: cannot open file" when it cannot be read).
std::vector<bezier::Patch> readPatchFile(const std::string& path, const std::string& displayName);

}  // namespace lancer
