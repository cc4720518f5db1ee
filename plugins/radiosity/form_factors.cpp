#include "plugins/radiosity/form_factors.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/math/float_error.h"
#include "core/scene/scene.h"

namespace lancer::radiosity {
namespace {

// A 64-bit mix (SplitMix64's finaliser): decorrelated uniforms from (seed, index).
uint64_t mix(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
float uniform(uint64_t& state) {
  state = mix(state + 0x9e3779b97f4a7c15ULL);
  return float(state >> 40) * 0x1p-24f;
}

// Rounding bound of a point interpolated from the patch's corners: a few ulps of the
// largest coordinate involved (the bilinear map is 12 multiplies and adds a component).
Vec3f pointError(const Vec3f& p) {
  float m = std::max(std::abs(p.x), std::max(std::abs(p.y), std::abs(p.z)));
  return Vec3f(gamma(16) * m);
}

}  // namespace

bool SceneVisibility::visible(const Vec3f& x, const Vec3f& nx, const Vec3f& y, const Vec3f& ny) const {
  rays_.fetch_add(1, std::memory_order_relaxed);
  Vec3f d = y - x;
  Vec3f from = offsetRayOrigin(x, pointError(x), nx, d);
  Vec3f to = offsetRayOrigin(y, pointError(y), ny, -d);
  Ray ray;
  ray.origin = from;
  ray.direction = to - from;
  ray.tMin = 0;
  ray.tMax = 1;
  ray.mask = kShadowRayMask;
  if (!isValidRay(ray)) return false;
  return !scene_.accelerator->occluded(ray);
}

ElementPoint pointOn(const Mesh& mesh, const Element& e, float u, float v) {
  const Patch& patch = mesh.patches[e.patch];
  float s = e.s0 + u * (e.s1 - e.s0), t = e.t0 + v * (e.t1 - e.t0);
  float w = e.area > 0 ? patch.jacobian(s, t) * (e.s1 - e.s0) * (e.t1 - e.t0) / e.area : 1;
  return {patch.at(s, t), w};
}

bool facing(const Mesh& mesh, const Element& i, const Element& j) {
  const Patch& pi = mesh.patches[i.patch];
  const Patch& pj = mesh.patches[j.patch];
  bool jInFront = false, iInFront = false;
  for (int k = 0; k < 4; ++k) {
    jInFront = jInFront || dot(j.corner(pj, k) - i.centre, pi.normal) > 0;
    iInFront = iInFront || dot(i.corner(pi, k) - j.centre, pj.normal) > 0;
  }
  // Corners can all lie on the other's plane for coplanar elements: those see nothing.
  return jInFront && iInFront;
}

float pointToPolygon(const Vec3f& x, const Vec3f& n, const Vec3f* v, int count, Vec3f* visibleCentre) {
  // Clip the polygon to the half-space in front of x's tangent plane (Sutherland-Hodgman
  // against one plane): only that part is seen.
  Vec3f clipped[8];
  int m = 0;
  for (int k = 0; k < count; ++k) {
    const Vec3f& a = v[k];
    const Vec3f& b = v[(k + 1) % count];
    float ha = dot(a - x, n), hb = dot(b - x, n);
    if (ha >= 0) clipped[m++] = a;
    if ((ha >= 0) != (hb >= 0)) clipped[m++] = a + (b - a) * (ha / (ha - hb));
  }
  if (m < 3) return 0;
  if (visibleCentre) {
    Vec3f c(0.f);
    for (int k = 0; k < m; ++k) c += clipped[k];
    *visibleCentre = c / float(m);
  }
  // Lambert's contour integral: F = 1/(2 pi) Sum_k gamma_k n . (R_k x R_k+1) / |R_k x R_k+1|,
  // gamma_k the angle between R_k = v_k - x and R_k+1. In double: points on an edge of the
  // polygon (a shared edge) make R_k short.
  double sum = 0;
  for (int k = 0; k < m; ++k) {
    Vec3d a(clipped[k].x - x.x, clipped[k].y - x.y, clipped[k].z - x.z);
    const Vec3f& nb = clipped[(k + 1) % m];
    Vec3d b(nb.x - x.x, nb.y - x.y, nb.z - x.z);
    Vec3d c = cross(a, b);
    double lc = length(c);
    if (!(lc > 0)) continue;  // an edge through x, or a vertex at x: it subtends nothing
    double gamma = std::atan2(lc, dot(a, b));
    sum += gamma * dot(Vec3d(n.x, n.y, n.z), c) / lc;
  }
  return float(std::abs(sum) / (2 * M_PI));
}

float formFactor(const Mesh& mesh, uint32_t i, uint32_t j, int samples, uint64_t seed,
                 const Visibility& vis) {
  const Element& ei = mesh.elements[i];
  const Element& ej = mesh.elements[j];
  const Patch& pj = mesh.patches[ej.patch];
  const Vec3f ni = mesh.patches[ei.patch].normal, nj = pj.normal;
  Vec3f polygon[4];
  for (int c = 0; c < 4; ++c) polygon[c] = ej.corner(pj, c);
  const int corners = pj.triangle && ej.t1 == 1.0f ? 3 : 4;
  const int n = std::max(1, samples);
  // m x m strata (the largest square up to n); samples beyond it are uniform.
  const int m = std::max(1, int(std::floor(std::sqrt(double(n)))));
  uint64_t state = mix(seed ^ mix((uint64_t(i) << 32) ^ j));
  // x_k runs over an m x m grid of strata of i, y_k (the shadow rays' targets) over the
  // same grid of j in a random order (a shuffle per pair), so that the pairs are independent.
  const int cells = m * m;
  thread_local std::vector<int> order;
  order.resize(size_t(cells));
  std::iota(order.begin(), order.end(), 0);
  for (int k = cells - 1; k > 0; --k)
    std::swap(order[size_t(k)], order[size_t(std::min(k, int(uniform(state) * float(k + 1))))]);
  double sum = 0;
  for (int k = 0; k < n; ++k) {
    const bool stratified = k < cells;
    const int cx = stratified ? k : 0, cy = stratified ? order[size_t(k)] : 0;
    const float w = stratified ? 1.0f / m : 1.0f;
    const int mm = stratified ? m : 1;
    ElementPoint x =
        pointOn(mesh, ei, (float(cx % mm) + uniform(state)) * w, (float(cx / mm) + uniform(state)) * w);
    ElementPoint y =
        pointOn(mesh, ej, (float(cy % mm) + uniform(state)) * w, (float(cy / mm) + uniform(state)) * w);
    // j emits from its front only.
    if (dot(x.p - ej.centre, nj) <= 0 && dot(x.p - polygon[0], nj) <= 0) continue;
    Vec3f visibleCentre;
    float f = pointToPolygon(x.p, ni, polygon, corners, &visibleCentre);
    if (f <= 0) continue;
    // The shadow ray's target must be a point of j that x can see: one behind x's plane
    // (j straddles it) is replaced by the centre of j's part in front of it.
    Vec3f target = y.p;
    if (dot(target - x.p, ni) <= 0) target = visibleCentre;
    if (!vis.visible(x.p, ni, target, nj)) continue;
    sum += double(x.weight) * f;
  }
  return float(sum / n);
}

float formFactorEstimate(const Mesh& mesh, const Element& i, const Element& j) {
  const Vec3f ni = mesh.patches[i.patch].normal, nj = mesh.patches[j.patch].normal;
  Vec3f r = j.centre - i.centre;
  float d2 = dot(r, r);
  if (!(d2 > 0)) return 1;
  float inv = 1 / std::sqrt(d2);
  float ci = dot(ni, r) * inv, cj = -dot(nj, r) * inv;
  // An element that reaches across the other's plane is partly behind it: the centres'
  // cosines say nothing then, so the estimate takes the full cosine (and refines).
  auto straddles = [&](const Element& e, const Vec3f& origin, const Vec3f& n) {
    const Patch& p = mesh.patches[e.patch];
    bool above = false, below = false;
    for (int k = 0; k < 4; ++k) {
      float h = dot(e.corner(p, k) - origin, n);
      above = above || h > 0;
      below = below || h < 0;
    }
    return above && below;
  };
  if (straddles(j, i.centre, ni)) ci = 1;
  if (straddles(i, j.centre, nj)) cj = 1;
  ci = std::max(ci, 0.0f);
  cj = std::max(cj, 0.0f);
  return ci * cj * j.area / (kPi * d2 + j.area);
}

std::vector<HemicubePolygon> hemicubePolygons(const Mesh& mesh, const std::vector<uint32_t>& leaves) {
  std::vector<HemicubePolygon> polygons;
  polygons.reserve(leaves.size() + mesh.occluders.size());
  for (size_t k = 0; k < leaves.size(); ++k) {
    const Element& e = mesh.elements[leaves[k]];
    const Patch& p = mesh.patches[e.patch];
    HemicubePolygon poly;
    for (int c = 0; c < 4; ++c) poly.v[c] = e.corner(p, c);
    // An element at the collapsed corner of a triangle patch is a triangle.
    poly.count = (p.triangle && e.t1 == 1.0f) ? 3 : 4;
    poly.id = int(k);
    poly.oneSided = true;  // an element emits from its front only
    polygons.push_back(poly);
  }
  for (const Occluder& o : mesh.occluders) {
    HemicubePolygon poly;
    for (int c = 0; c < 3; ++c) poly.v[c] = o.v[c];
    poly.v[3] = o.v[2];
    poly.count = 3;
    polygons.push_back(poly);
  }
  return polygons;
}

}  // namespace lancer::radiosity
