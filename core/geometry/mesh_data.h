// Triangle meshes as read from files (OBJ, PLY), before they are placed in a scene.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/math/vec.h"

namespace lancer {

struct MeshData {
  std::vector<Vec3f> positions;
  std::vector<Vec3f> normals;     // empty, or one per position
  std::vector<Vec2f> uvs;         // empty, or one per position
  std::vector<uint32_t> indices;  // three per triangle, right-hand-rule winding preserved
};

// Reads an OBJ or PLY file (chosen by extension, case-insensitive; anything else is an
// error). displayName is how the file is named in messages (usually the path as the
// scene wrote it). Errors: throw lancer::Error("DISPLAYNAME:LINE: message") for
// problems at a line (for binary PLY the "line" is the header line or, for data, say
// e.g. "DISPLAYNAME: binary data: ..."), "DISPLAYNAME: message" otherwise (cannot open
// file, no triangles).
MeshData loadMeshFile(const std::string& path, const std::string& displayName);
// The whole of a geometry file (meshes, hair strands) as bytes; an Error "name: cannot
// open file (...)" or "cannot read file (...)" otherwise.
std::string readFileBytes(const std::string& path, const std::string& displayName);

}  // namespace lancer
