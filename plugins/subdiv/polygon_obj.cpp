// A polygon-preserving OBJ read for subdivision control meshes. The core's OBJ reader
// triangulates, which would change the Catmull-Clark surface, so this keeps each `f` line
// as one n-gon. Only `v` and `f` matter; vt, vn, g, o, s, usemtl, mtllib, l, ... are ignored.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "plugins/subdiv/subdiv_mesh.h"

namespace lancer::subdiv {

ControlMesh readPolygonObj(const std::string& path, const std::string& name) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(name + ": cannot open file");
  ControlMesh mesh;
  std::vector<long> raw;  // face indices, zero-based
  std::string line;
  int number = 0;
  auto fail = [&](const std::string& message) { throw Error(name + ":" + std::to_string(number) + ": " + message); };
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream s(line);
    std::string tag;
    if (!(s >> tag) || tag[0] == '#') continue;
    if (tag == "v") {
      Vec3d p;
      for (int k = 0; k < 3; ++k) {
        std::string t;
        char* end = nullptr;
        if (!(s >> t)) fail("a vertex needs 3 coordinates");
        p[k] = std::strtod(t.c_str(), &end);
        if (*end != '\0' || !std::isfinite(p[k])) fail("expected a finite number, got " + quotedToken(t));
      }
      mesh.vertices.push_back(p);
    } else if (tag == "f") {
      std::string t;
      int count = 0;
      size_t first = raw.size();
      while (s >> t) {
        // v, v/vt, v//vn or v/vt/vn: only the position index matters here.
        std::string head = t.substr(0, t.find('/'));
        char* end = nullptr;
        long i = std::strtol(head.c_str(), &end, 10);
        if (head.empty() || *end != '\0' || i == 0) fail("expected a vertex index, got " + quotedToken(t));
        // A negative index counts back from the vertices read so far.
        if (i < 0) i = long(mesh.vertices.size()) + i + 1;
        if (i < 1 || i > long(mesh.vertices.size()))
          fail("vertex index " + head + " is out of range (" + std::to_string(mesh.vertices.size()) +
               " vertices so far)");
        for (size_t k = first; k < raw.size(); ++k)
          if (raw[k] == i - 1) fail("a face uses vertex " + std::to_string(i) + " twice");
        raw.push_back(i - 1);
        ++count;
      }
      if (count < 3) fail("a face needs at least 3 vertices, got " + std::to_string(count));
      mesh.faceSizes.push_back(count);
    }
  }
  if (mesh.faceSizes.empty()) throw Error(name + ": no faces");
  for (long i : raw) mesh.faceIndices.push_back(int(i));
  return mesh;
}

}  // namespace lancer::subdiv
