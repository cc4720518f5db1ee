#include "plugins/hair/deep_shadow_map.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <istream>
#include <limits>
#include <ostream>

namespace lancer::hair {

std::vector<VisibilityVertex> compressVisibility(const std::vector<VisibilityVertex>& samples,
                                                 float epsilon) {
  std::vector<VisibilityVertex> out;
  const size_t n = samples.size();
  if (n == 0) return out;
  out.push_back(samples[0]);
  // The current segment starts at `origin` (a vertex already output, within epsilon of
  // the samples it closes). A line from it with slope m passes within epsilon of sample
  // (z_j, v_j), z_j > z0, exactly when
  //     v_j - eps <= v0 + m (z_j - z0) <= v_j + eps
  // i.e. m in [(v_j - eps - v0) / (z_j - z0), (v_j + eps - v0) / (z_j - z0)].
  // The segment grows sample by sample while the intersection [lo, hi] of these intervals
  // (and m <= 0, which keeps the result non-increasing) is not empty. Samples at the
  // origin's own depth (the second vertex of a step) constrain no slope: they join when
  // they are within epsilon of v0.
  VisibilityVertex origin = samples[0];
  size_t i = 1;
  while (i < n) {
    double lo = -std::numeric_limits<double>::infinity(), hi = 0;
    size_t j = i;
    bool covered = false, sloped = false;
    size_t last = i;
    for (; j < n; ++j) {
      double dz = double(samples[j].depth) - origin.depth;
      double dv = double(samples[j].visibility) - origin.visibility;
      if (dz <= 0) {
        if (std::abs(dv) > epsilon) break;
      } else {
        double nlo = std::max(lo, (dv - epsilon) / dz), nhi = std::min(hi, (dv + epsilon) / dz);
        if (nlo > nhi) break;
        lo = nlo, hi = nhi;
        sloped = true;
      }
      covered = true;
      last = j;
    }
    if (!covered) {
      // Sample i lies at the origin's depth, more than epsilon away: a step, kept exactly
      // (two vertices at one depth).
      origin = samples[i];
      out.push_back(origin);
      ++i;
      continue;
    }
    if (!sloped) {
      // Only samples at the origin's depth, all within epsilon: nothing to draw yet.
      i = j;
      continue;
    }
    // End the segment at the depth of the last sample it covers, on the line of the
    // middle slope of [lo, hi] (every slope there keeps every covered sample within
    // epsilon; the middle leaves the most room to the next segment's origin).
    double m = 0.5 * (lo + hi);
    if (!std::isfinite(m)) m = hi;
    const double dzLast = double(samples[last].depth) - origin.depth;
    // Visibility is >= 0: when the middle slope would end below 0 and the slope that
    // ends at 0 is allowed too, take that one. (Otherwise the line may end up to epsilon
    // below 0, which the lookup clamps.)
    if (origin.visibility + m * dzLast < 0 && -origin.visibility / dzLast <= hi)
      m = -origin.visibility / dzLast;
    VisibilityVertex end;
    end.depth = samples[last].depth;
    end.visibility = float(origin.visibility + m * (double(end.depth) - origin.depth));
    // float rounding must not lift the line above its origin (monotone).
    end.visibility = std::min(end.visibility, origin.visibility);
    out.push_back(end);
    origin = end;
    i = last + 1;
  }
  // A last flat stretch adds nothing: V stays at the last value after the last vertex.
  return out;
}

float evaluateVisibility(const VisibilityVertex* v, size_t n, float depth) {
  if (n == 0) return 1;
  if (depth < v[0].depth) return std::clamp(v[0].visibility, 0.0f, 1.0f);
  // The first vertex deeper than `depth`; interpolate from the one before it.
  const VisibilityVertex* k =
      std::upper_bound(v, v + n, depth, [](float d, const VisibilityVertex& x) { return d < x.depth; });
  if (k == v + n) return std::clamp(v[n - 1].visibility, 0.0f, 1.0f);
  const VisibilityVertex& a = k[-1];
  const VisibilityVertex& b = k[0];
  float w = (depth - a.depth) / (b.depth - a.depth);  // a.depth <= depth < b.depth
  return std::clamp(a.visibility + (b.visibility - a.visibility) * w, 0.0f, 1.0f);
}

void DeepShadowMap::setPerspective(const Vec3f& position, const Vec3f& axis, float tanHalfAngle, bool cube) {
  projection = Projection::Perspective;
  origin = position;
  if (cube) {
    // Six 90-degree frusta (tan 45 = 1) around the light, one per signed axis.
    faceCount = 6;
    tanHalf = 1;
    for (int f = 0; f < 6; ++f) {
      Vec3f forward(0.f);
      forward[f / 2] = f % 2 ? -1.0f : 1.0f;
      faces[f].forward = forward;
      orthonormalBasis(forward, faces[f].right, faces[f].up);
    }
  } else {
    faceCount = 1;
    tanHalf = tanHalfAngle;
    faces[0].forward = normalize(axis);
    orthonormalBasis(faces[0].forward, faces[0].right, faces[0].up);
  }
}

void DeepShadowMap::setOrthographic(const Vec3f& direction, const Vec3f& centre, float radius) {
  projection = Projection::Orthographic;
  faceCount = 1;
  faces[0].forward = normalize(direction);
  orthonormalBasis(faces[0].forward, faces[0].right, faces[0].up);
  // A square of half-width radius, perpendicular to the light, just before the scene's
  // bounding sphere: every texel ray starts there, so depths are >= 0 in the scene.
  halfWidth = radius;
  origin = centre - faces[0].forward * radius;
}

float DeepShadowMap::depthOf(const Vec3f& p) const {
  if (projection == Projection::Perspective) return length(p - origin);
  return dot(p - origin, faces[0].forward);
}

void DeepShadowMap::texelRay(int face, float x, float y, Vec3f& o, Vec3f& d) const {
  const Face& f = faces[face];
  // Texel coordinates [0, resolution] map to s, t in [-1, 1] across the face.
  float s = 2 * x / resolution - 1, t = 2 * y / resolution - 1;
  if (projection == Projection::Perspective) {
    o = origin;
    d = normalize(f.forward + (f.right * s + f.up * t) * tanHalf);
  } else {
    o = origin + (f.right * s + f.up * t) * halfWidth;
    d = f.forward;
  }
}

bool DeepShadowMap::locate(const Vec3f& p, int& face, float& x, float& y) const {
  Vec3f d = p - origin;
  float s, t;
  if (projection == Projection::Perspective) {
    if (faceCount == 6) {
      // The face of the dominant axis: its forward component is the largest, so s and t
      // (the other two over it) are within [-1, 1].
      int axis = std::abs(d.x) >= std::abs(d.y) ? (std::abs(d.x) >= std::abs(d.z) ? 0 : 2)
                                                : (std::abs(d.y) >= std::abs(d.z) ? 1 : 2);
      face = axis * 2 + (d[axis] < 0 ? 1 : 0);
    } else {
      face = 0;
    }
    const Face& f = faces[face];
    // The perspective projection: the point's offsets across the face over its distance
    // along the face's axis, in units of the face's half-width at unit distance.
    float z = dot(d, f.forward);
    if (!(z > 0)) return false;
    s = dot(d, f.right) / (z * tanHalf);
    t = dot(d, f.up) / (z * tanHalf);
  } else {
    face = 0;
    s = dot(d, faces[0].right) / halfWidth;
    t = dot(d, faces[0].up) / halfWidth;
  }
  if (!(std::abs(s) <= 1.0f && std::abs(t) <= 1.0f)) return false;
  x = (s + 1) * 0.5f * resolution;
  y = (t + 1) * 0.5f * resolution;
  return true;
}

float DeepShadowMap::texelWidth(float depth) const {
  // A texel is 2 tanHalf / resolution wide on the plane at unit distance along the face's
  // axis; seen from the light along a ray of length `depth` it is at most depth times that
  // (the plane recedes off-axis, so the texel only narrows there).
  if (projection == Projection::Perspective) return std::abs(depth) * 2 * tanHalf / resolution;
  return 2 * halfWidth / resolution;
}

float DeepShadowMap::visibility(const Vec3f& p, float bias) const {
  int face;
  float x, y;
  if (resolution <= 0 || !locate(p, face, x, y)) return 1;
  float depth = depthOf(p) - bias;
  const int last = resolution - 1;
  if (filter == Filter::Nearest)
    return texelVisibility(face, std::clamp(int(x), 0, last), std::clamp(int(y), 0, last), depth);
  // Bilinear between the four texels whose centres (i + 1/2) surround (x, y); at a face's
  // edge the outer texels are clamped to the edge (no filtering across cube faces).
  float fx = x - 0.5f, fy = y - 0.5f;
  int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  float wx = fx - x0, wy = fy - y0;
  int xa = std::clamp(x0, 0, last), xb = std::clamp(x0 + 1, 0, last);
  int ya = std::clamp(y0, 0, last), yb = std::clamp(y0 + 1, 0, last);
  float v00 = texelVisibility(face, xa, ya, depth), v10 = texelVisibility(face, xb, ya, depth);
  float v01 = texelVisibility(face, xa, yb, depth), v11 = texelVisibility(face, xb, yb, depth);
  return (v00 * (1 - wx) + v10 * wx) * (1 - wy) + (v01 * (1 - wx) + v11 * wx) * wy;
}

namespace {

constexpr char kMagic[8] = {'L', 'D', 'S', 'M', '0', '0', '0', '1'};

template <typename T>
void put(std::ostream& out, const T& value) {
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}
template <typename T>
bool get(std::istream& in, T& value) {
  return bool(in.read(reinterpret_cast<char*>(&value), sizeof(T)));
}

}  // namespace

void DeepShadowMap::write(std::ostream& out) const {
  out.write(kMagic, sizeof kMagic);
  put(out, uint8_t(projection));
  put(out, uint8_t(filter));
  put(out, int32_t(resolution));
  put(out, int32_t(faceCount));
  for (const Face& f : faces) put(out, f);
  put(out, origin);
  put(out, tanHalf);
  put(out, halfWidth);
  put(out, exactVertices);
  put(out, int32_t(raysPerTexel));
  put(out, epsilon);
  put(out, uint64_t(offsets.size()));
  put(out, uint64_t(vertices.size()));
  out.write(reinterpret_cast<const char*>(offsets.data()),
            std::streamsize(offsets.size() * sizeof(uint32_t)));
  out.write(reinterpret_cast<const char*>(vertices.data()),
            std::streamsize(vertices.size() * sizeof(VisibilityVertex)));
}

std::unique_ptr<DeepShadowMap> DeepShadowMap::read(std::istream& in) {
  char magic[sizeof kMagic];
  if (!in.read(magic, sizeof magic) || std::memcmp(magic, kMagic, sizeof magic) != 0) return nullptr;
  auto map = std::make_unique<DeepShadowMap>();
  uint8_t projection = 0, filter = 0;
  int32_t resolution = 0, faceCount = 0, rays = 0;
  uint64_t offsetCount = 0, vertexCount = 0;
  if (!get(in, projection) || !get(in, filter) || !get(in, resolution) || !get(in, faceCount)) return nullptr;
  for (Face& f : map->faces)
    if (!get(in, f)) return nullptr;
  if (!get(in, map->origin) || !get(in, map->tanHalf) || !get(in, map->halfWidth) ||
      !get(in, map->exactVertices) || !get(in, rays) || !get(in, map->epsilon) || !get(in, offsetCount) ||
      !get(in, vertexCount))
    return nullptr;
  if (projection > 1 || filter > 1 || resolution <= 0 || (faceCount != 1 && faceCount != 6)) return nullptr;
  if (offsetCount != uint64_t(faceCount) * uint64_t(resolution) * uint64_t(resolution) + 1) return nullptr;
  map->projection = Projection(projection);
  map->filter = Filter(filter);
  map->resolution = resolution;
  map->faceCount = faceCount;
  map->raysPerTexel = rays;
  map->offsets.resize(offsetCount);
  map->vertices.resize(vertexCount);
  if (!in.read(reinterpret_cast<char*>(map->offsets.data()), std::streamsize(offsetCount * sizeof(uint32_t))))
    return nullptr;
  if (!in.read(reinterpret_cast<char*>(map->vertices.data()),
               std::streamsize(vertexCount * sizeof(VisibilityVertex))))
    return nullptr;
  // A truncated or foreign file must not index out of range.
  if (map->offsets.front() != 0 || map->offsets.back() != vertexCount) return nullptr;
  for (size_t k = 1; k < offsetCount; ++k)
    if (map->offsets[k] < map->offsets[k - 1]) return nullptr;
  return map;
}

}  // namespace lancer::hair
