#include "plugins/radiosity/bake.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <istream>
#include <map>
#include <ostream>
#include <tuple>
#include <type_traits>

namespace lancer::radiosity {
namespace {

// The radiosity at a vertex is the area-weighted mean of the leaves that have it as a
// corner on the same surface: leaves whose corner falls on the same point (to a
// 1e-5 of the scene's size) with the same normal (to 1e-3).
struct VertexKey {
  int64_t p[3];
  int32_t n[3];
  bool operator<(const VertexKey& o) const {
    return std::tie(p[0], p[1], p[2], n[0], n[1], n[2]) <
           std::tie(o.p[0], o.p[1], o.p[2], o.n[0], o.n[1], o.n[2]);
  }
};

struct Accumulator {
  Color sum;
  double weight = 0;
};

template <typename T>
void writeVector(std::ostream& out, const std::vector<T>& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  uint64_t n = v.size();
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  out.write(reinterpret_cast<const char*>(v.data()), std::streamsize(n * sizeof(T)));
}
template <typename T>
bool readVector(std::istream& in, std::vector<T>& v, uint64_t limit = uint64_t(1) << 32) {
  uint64_t n = 0;
  if (!in.read(reinterpret_cast<char*>(&n), sizeof n) || n > limit) return false;
  v.resize(n);
  return bool(in.read(reinterpret_cast<char*>(v.data()), std::streamsize(n * sizeof(T))));
}

constexpr char kMagic[] = "lancer radiosity bake 1";

}  // namespace

std::unique_ptr<RadiosityBake> RadiosityBake::fromMesh(const Mesh& mesh, Mode mode,
                                                       const LightMapOptions& lm) {
  auto bake = std::make_unique<RadiosityBake>();
  bake->mode = mode;
  bake->frontPatch = mesh.frontPatch;
  bake->backPatch = mesh.backPatch;
  bake->triangleSlot = mesh.triangleSlot;
  bake->nodes.resize(mesh.elements.size());
  for (size_t i = 0; i < mesh.elements.size(); ++i) {
    const Element& e = mesh.elements[i];
    Node& n = bake->nodes[i];
    n.child = e.child;
    n.axis = e.axis;
    n.s0 = e.s0, n.s1 = e.s1, n.t0 = e.t0, n.t1 = e.t1;
    n.split = e.axis == 0 ? 0.5f * (e.s0 + e.s1) : 0.5f * (e.t0 + e.t1);
    for (Color& c : n.corner) c = e.radiosity - e.emission;
  }

  // Per-vertex radiosity at the leaves' corners.
  Vec3f lower(std::numeric_limits<float>::infinity()), upper(-std::numeric_limits<float>::infinity());
  for (const Patch& p : mesh.patches)
    for (const Vec3f& c : p.c) lower = min(lower, c), upper = max(upper, c);
  const double quantum = std::max(1e-30, 1e-5 * double(length(upper - lower)));
  auto keyOf = [&](const Vec3f& p, const Vec3f& n) {
    VertexKey k;
    for (int a = 0; a < 3; ++a) {
      k.p[a] = int64_t(std::llround(double(p[a]) / quantum));
      k.n[a] = int32_t(std::lround(n[a] * 1000.0f));
    }
    return k;
  };
  std::vector<uint32_t> leaves = mesh.leaves();
  std::map<VertexKey, Accumulator> vertices;
  for (uint32_t i : leaves) {
    const Element& e = mesh.elements[i];
    const Patch& p = mesh.patches[e.patch];
    for (int k = 0; k < 4; ++k) {
      Accumulator& a = vertices[keyOf(e.corner(p, k), p.normal)];
      a.sum += (e.radiosity - e.emission) * e.area;
      a.weight += e.area;
    }
  }
  for (uint32_t i : leaves) {
    const Element& e = mesh.elements[i];
    const Patch& p = mesh.patches[e.patch];
    for (int k = 0; k < 4; ++k) {
      const Accumulator& a = vertices[keyOf(e.corner(p, k), p.normal)];
      if (a.weight > 0) bake->nodes[i].corner[k] = a.sum / float(a.weight);
    }
  }

  bake->patches.resize(mesh.patches.size());
  for (size_t i = 0; i < mesh.patches.size(); ++i) {
    BakedPatch& b = bake->patches[i];
    b.patch = mesh.patches[i];
    const Vec3f* c = b.patch.c;
    float size = std::max(length(c[2] - c[0]), length(c[3] - c[1]));
    b.parallelogram = b.patch.triangle || length(c[0] + c[2] - c[1] - c[3]) <= 1e-6f * size;
  }

  if (mode == Mode::LightMap) {
    // Texel density: the given one, or one that fills an atlas about width^2 texels with
    // the charts at half coverage (padding and shelves take the rest).
    float density = lm.texelsPerUnit;
    if (!(density > 0)) {
      double area = 0;
      for (const Patch& p : mesh.patches) area += p.area;
      density = area > 0 ? float(std::sqrt(0.5 * double(lm.width) * lm.width / area)) : 1;
    }
    std::vector<Chart> charts(mesh.patches.size());
    for (size_t i = 0; i < charts.size(); ++i) {
      const Vec3f* c = mesh.patches[i].c;
      float sideS = std::max(length(c[1] - c[0]), length(c[2] - c[3]));
      float sideT = std::max(length(c[3] - c[0]), length(c[2] - c[1]));
      // At least 2 texels a side (a bilinear lookup then stays inside the chart's values).
      charts[i].width = std::clamp(int(std::ceil(sideS * density)), 2, 1 << 14);
      charts[i].height = std::clamp(int(std::ceil(sideT * density)), 2, 1 << 14);
    }
    int width = lm.width;
    for (const Chart& c : charts) width = std::max(width, c.width + 2 * lm.padding);
    int height = packCharts(charts, lm.padding, width);
    for (size_t i = 0; i < charts.size(); ++i) bake->patches[i].chart = charts[i];
    const RadiosityBake& self = *bake;
    bake->lightMap = bakeLightMap(charts, width, std::max(1, height), [&](size_t patch, float s, float t) {
      return self.atLeaves(uint32_t(patch), s, t);
    });
  }
  return bake;
}

Color RadiosityBake::atLeaves(uint32_t patch, float s, float t) const {
  uint32_t e = patches[patch].patch.root;
  while (nodes[e].child >= 0) {
    const Node& n = nodes[e];
    e = uint32_t(n.child) + ((n.axis == 0 ? s : t) >= n.split ? 1 : 0);
  }
  const Node& n = nodes[e];
  float u = n.s1 > n.s0 ? std::clamp((s - n.s0) / (n.s1 - n.s0), 0.0f, 1.0f) : 0.5f;
  float v = n.t1 > n.t0 ? std::clamp((t - n.t0) / (n.t1 - n.t0), 0.0f, 1.0f) : 0.5f;
  return (n.corner[0] * (1 - u) + n.corner[1] * u) * (1 - v) + (n.corner[3] * (1 - u) + n.corner[2] * u) * v;
}

bool RadiosityBake::lookup(uint32_t object, uint32_t tri, float b1, float b2, bool front,
                           Color& radiosity) const {
  const auto& table = front ? frontPatch : backPatch;
  if (object >= table.size() || tri >= table[object].size()) return false;
  const uint32_t index = table[object][tri];
  if (index == kNoTriangle) return false;
  const BakedPatch& bp = patches[index];
  const Patch& p = bp.patch;
  const int slot = triangleSlot[object][tri];
  // The triangle's vertex weights, moved onto the patch's corners.
  const float w[3] = {1 - b1 - b2, b1, b2};
  float W[4] = {0, 0, 0, 0};
  for (int k = 0; k < 3; ++k) W[p.cornerOf[slot][k]] += w[k];
  float s, t;
  if (p.triangle) {
    // p(s, t) = (1-s)(1-t) c0 + s(1-t) c1 + t c2: t is c2's weight, s = w1 / (1 - t).
    t = std::clamp(W[2] + W[3], 0.0f, 1.0f);
    s = t < 1 ? std::clamp(W[1] / (1 - t), 0.0f, 1.0f) : 0.0f;
  } else if (bp.parallelogram) {
    // Corner (s, t): c0 (0,0), c1 (1,0), c2 (1,1), c3 (0,1), and the map is affine.
    s = std::clamp(W[1] + W[2], 0.0f, 1.0f);
    t = std::clamp(W[2] + W[3], 0.0f, 1.0f);
  } else {
    Vec2f st = p.inverse(p.c[0] * W[0] + p.c[1] * W[1] + p.c[2] * W[2] + p.c[3] * W[3]);
    s = st.x;
    t = st.y;
  }
  radiosity = mode == Mode::LightMap ? lightMap.sample(bp.chart, s, t) : atLeaves(index, s, t);
  return true;
}

void RadiosityBake::write(std::ostream& out) const {
  out.write(kMagic, sizeof kMagic);
  uint8_t m = mode == Mode::LightMap ? 1 : 0;
  out.write(reinterpret_cast<const char*>(&m), 1);
  writeVector(out, patches);
  writeVector(out, nodes);
  for (const auto* table : {&frontPatch, &backPatch}) {
    uint64_t n = table->size();
    out.write(reinterpret_cast<const char*>(&n), sizeof n);
    for (const auto& v : *table) writeVector(out, v);
  }
  uint64_t n = triangleSlot.size();
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  for (const auto& v : triangleSlot) writeVector(out, v);
  int32_t size[2] = {lightMap.width, lightMap.height};
  out.write(reinterpret_cast<const char*>(size), sizeof size);
  writeVector(out, lightMap.rgb);
  std::string text = stats.dump();
  std::vector<char> chars(text.begin(), text.end());
  writeVector(out, chars);
}

std::unique_ptr<RadiosityBake> RadiosityBake::read(std::istream& in) {
  char magic[sizeof kMagic];
  if (!in.read(magic, sizeof magic) || std::memcmp(magic, kMagic, sizeof kMagic) != 0) return nullptr;
  auto bake = std::make_unique<RadiosityBake>();
  uint8_t m = 0;
  if (!in.read(reinterpret_cast<char*>(&m), 1)) return nullptr;
  bake->mode = m ? Mode::LightMap : Mode::Vertex;
  if (!readVector(in, bake->patches) || !readVector(in, bake->nodes)) return nullptr;
  for (auto* table : {&bake->frontPatch, &bake->backPatch}) {
    uint64_t n = 0;
    if (!in.read(reinterpret_cast<char*>(&n), sizeof n) || n > (uint64_t(1) << 32)) return nullptr;
    table->resize(n);
    for (auto& v : *table)
      if (!readVector(in, v)) return nullptr;
  }
  uint64_t n = 0;
  if (!in.read(reinterpret_cast<char*>(&n), sizeof n) || n > (uint64_t(1) << 32)) return nullptr;
  bake->triangleSlot.resize(n);
  for (auto& v : bake->triangleSlot)
    if (!readVector(in, v)) return nullptr;
  int32_t size[2];
  if (!in.read(reinterpret_cast<char*>(size), sizeof size)) return nullptr;
  bake->lightMap.width = size[0];
  bake->lightMap.height = size[1];
  if (!readVector(in, bake->lightMap.rgb)) return nullptr;
  if (bake->lightMap.rgb.size() != size_t(std::max(0, size[0])) * size_t(std::max(0, size[1])) * 3)
    return nullptr;
  std::vector<char> chars;
  if (!readVector(in, chars)) return nullptr;
  bake->stats = nlohmann::ordered_json::parse(std::string(chars.begin(), chars.end()), nullptr, false);
  if (bake->stats.is_discarded()) return nullptr;
  // A cached file is ours, but check the indices the lookups follow.
  for (const Node& node : bake->nodes)
    if (node.child >= 0 && size_t(node.child) + 1 >= bake->nodes.size()) return nullptr;
  for (const BakedPatch& p : bake->patches)
    if (p.patch.root >= bake->nodes.size()) return nullptr;
  for (const auto* table : {&bake->frontPatch, &bake->backPatch})
    for (const auto& v : *table)
      for (uint32_t i : v)
        if (i != kNoTriangle && i >= bake->patches.size()) return nullptr;
  return bake;
}

}  // namespace lancer::radiosity
