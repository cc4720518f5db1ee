// The hemicube rasterizer (hemicube.h). formFactors puts the polygons once into the
// cube's frame, then draws them face by face into one z-buffer: clip to the face's view
// frustum, project onto the face's image plane, scan-convert with 1/depth, and finally add
// each covered cell's delta form factor to the polygon that owns it.
#include "plugins/radiosity/hemicube.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace lancer::radiosity {

namespace {

// A clipped polygon has at most its 4 vertices plus one per clipping plane (5).
constexpr int kMaxVertices = 16;

// A point in the coordinates of one face: a across it, c up it, d along the face's axis
// (the depth). The face's image plane is d = 1; the point projects to (a / d, c / d).
struct FacePoint {
  float a, c, d;
};

// The five faces as axis permutations of the cube frame: the top looks along z, the sides
// along +x, -x, +y and -y with z as their vertical. Each is a rotation, so a plane's normal
// maps like a point and its offset normal . q stays the same.
inline FacePoint toFace(int face, const Vec3f& v) {
  switch (face) {
    case 0:
      return {v.x, v.y, v.z};
    case 1:
      return {v.y, v.z, v.x};
    case 2:
      return {-v.y, v.z, -v.x};
    case 3:
      return {-v.x, v.z, v.y};
    default:
      return {v.x, v.z, -v.y};
  }
}

// The view frustum of a face as half-spaces f(q) >= 0: the planes through p and the face's
// edges (|a| <= d, |c| <= d) and the near plane. For the top face the near plane is
// d = z >= near. A side face's bottom edge lies in the base plane (c = z >= 0), which is
// raised to z >= near; that also keeps d >= c >= near away from 0, so the sides use
// planes 0-3 only.
inline float clipDistance(int plane, bool top, const FacePoint& q, float near) {
  switch (plane) {
    case 0:
      return (top ? q.d : q.c) - near;
    case 1:
      return q.d - q.a;
    case 2:
      return q.d + q.a;
    case 3:
      return q.d - q.c;
    default:
      return q.d + q.c;
  }
}

// Where the edge from `in` (f = fIn >= 0) to `out` (f = fOut < 0) crosses f = 0. Always
// computed from the inside end: two polygons sharing the edge walk it in opposite
// directions and still make the same point bit for bit, so their images share the edge
// exactly (no gap, no double cover).
inline FacePoint crossing(const FacePoint& in, const FacePoint& out, float fIn, float fOut) {
  const float t = fIn / (fIn - fOut);
  return {in.a + t * (out.a - in.a), in.c + t * (out.c - in.c), in.d + t * (out.d - in.d)};
}

// An edge function E(x, y) = sdx (y - ay) - sdy (x - ax), > 0 inside the polygon. (ax, ay)
// is the edge's lower end in (y, x) order and (sdx, sdy) = sign (B - A): the polygon's
// orientation and the edge's direction enter only as an exact sign flip, so a shared edge
// gives two polygons exactly opposite values at every cell centre.
struct Edge {
  float ax, ay, sdx, sdy;
  bool includeZero;  // the top-left rule: see setup
};

struct CellRect {
  int x0, y0, x1, y1;  // inclusive; empty when x0 > x1
};

// Scan-converts the convex polygon (xs, ys) (cell units: cell (i, j) spans [i, i + 1] x
// [j, j + 1], its sample point the centre) into a width x height z-buffer. The depth test
// keeps the largest w = 1 / depth, with w = wx x + wy y + w0 (linear in screen space for a
// planar polygon). Returns the rectangle of the cells it may have written.
CellRect rasterize(const float* xs, const float* ys, int n, float wx, float wy, float w0, int id, int width,
                   int height, float* depth, int* owner) {
  CellRect none{0, 0, -1, -1};
  // Orientation by the shoelace formula; a polygon seen edge-on covers nothing.
  float area2 = 0, xmin = xs[0], xmax = xs[0], ymin = ys[0], ymax = ys[0];
  for (int k = 0; k < n; ++k) {
    const int l = k + 1 == n ? 0 : k + 1;
    area2 += xs[k] * ys[l] - xs[l] * ys[k];
    xmin = std::min(xmin, xs[k]), xmax = std::max(xmax, xs[k]);
    ymin = std::min(ymin, ys[k]), ymax = std::max(ymax, ys[k]);
  }
  if (!(std::abs(area2) > 0)) return none;
  // Cells whose centre lies in the bounding box: i + 1/2 in [xmin, xmax].
  const int i0 = std::max(0, int(std::ceil(xmin - 0.5f))),
            i1 = std::min(width - 1, int(std::floor(xmax - 0.5f)));
  const int j0 = std::max(0, int(std::ceil(ymin - 0.5f))),
            j1 = std::min(height - 1, int(std::floor(ymax - 0.5f)));
  if (i0 > i1 || j0 > j1) return none;

  Edge edges[kMaxVertices];
  int m = 0;
  const float orient = area2 > 0 ? 1.0f : -1.0f;
  for (int k = 0; k < n; ++k) {
    const int l = k + 1 == n ? 0 : k + 1;
    const bool swap = ys[l] < ys[k] || (ys[l] == ys[k] && xs[l] < xs[k]);
    const int a = swap ? l : k, b = swap ? k : l;
    if (xs[a] == xs[b] && ys[a] == ys[b]) continue;  // clipping can repeat a vertex
    // For a counter-clockwise polygon the inside is left of each directed edge P -> Q,
    // where cross(Q - P, X - P) > 0; walking the edge backwards (swap) flips the sign.
    const float s = swap ? -orient : orient;
    Edge& e = edges[m++];
    e.ax = xs[a], e.ay = ys[a], e.sdx = s * (xs[b] - xs[a]), e.sdy = s * (ys[b] - ys[a]);
    // A centre exactly on an edge (E = 0) belongs to the polygon whose inward normal,
    // grad E = (-sdy, sdx), points right, or straight up: of two polygons sharing the
    // edge (opposite gradients) exactly one takes it.
    e.includeZero = e.sdy < 0 || (e.sdy == 0 && e.sdx > 0);
  }
  if (m < 3) return none;

  CellRect written{width, height, -1, -1};
  float rowE[kMaxVertices];
  for (int j = j0; j <= j1; ++j) {
    const float yc = float(j) + 0.5f;
    // Along the row E is linear in x: each edge bounds the covered span from one side, at
    // its root x* = ax + E(ax, yc) / sdy. The span, widened by a cell for rounding, is then
    // tested exactly (the bounds only save testing the whole box).
    float lo = float(i0), hi = float(i1);
    bool empty = false;
    for (int k = 0; k < m; ++k) {
      const Edge& e = edges[k];
      rowE[k] = e.sdx * (yc - e.ay);
      if (e.sdy == 0) {
        if (rowE[k] < 0 || (rowE[k] == 0 && !e.includeZero)) empty = true;
        continue;
      }
      // sdy < 0: E grows with x, so cell i needs i + 1/2 >= x*; sdy > 0: i + 1/2 <= x*.
      // (floor and ceil leave a cell of slack on each side.)
      const float bound = e.ax + rowE[k] / e.sdy - 0.5f;
      if (e.sdy < 0)
        lo = std::max(lo, std::floor(bound));
      else
        hi = std::min(hi, std::ceil(bound));
    }
    if (empty || lo > hi) continue;
    const int ilo = int(lo), ihi = int(hi);
    float* depthRow = depth + size_t(j) * width;
    int* ownerRow = owner + size_t(j) * width;
    const float wRow = wy * yc + w0;
    bool any = false;
    for (int i = ilo; i <= ihi; ++i) {
      const float xc = float(i) + 0.5f;
      bool inside = true;
      for (int k = 0; k < m; ++k) {
        const Edge& e = edges[k];
        const float E = rowE[k] - e.sdy * (xc - e.ax);
        inside &= E > 0 || (E == 0 && e.includeZero);
      }
      if (!inside) continue;
      any = true;
      const float w = wx * xc + wRow;
      if (w > depthRow[i]) depthRow[i] = w, ownerRow[i] = id;
    }
    if (any) {
      written.x0 = std::min(written.x0, ilo), written.x1 = std::max(written.x1, ihi);
      written.y0 = std::min(written.y0, j), written.y1 = std::max(written.y1, j);
    }
  }
  return written;
}

}  // namespace

Hemicube::Hemicube(int resolution) : resolution_(resolution) {
  if (resolution < 2 || resolution % 2 != 0 || resolution > 1 << 14)
    throw Error("hemicube: resolution must be even, 2 to 16384, got " + std::to_string(resolution));
  const int res = resolution, half = res / 2;
  topFactors_.resize(size_t(res) * res);
  sideFactors_.resize(size_t(res) * half);
  depth_.assign(size_t(res) * res, 0.0f);
  owner_.assign(size_t(res) * res, -1);
  // Delta form factors at the cell centres, dA = (2 / res)^2. A top cell at (x, y, 1) is at
  // distance r = sqrt(x^2 + y^2 + 1) with cos theta = cos theta' = 1 / r, so
  //   dF = cos theta cos theta' dA / (pi r^2) = dA / (pi (x^2 + y^2 + 1)^2);
  // a side cell at (u, 1, z) (face y = 1) has cos theta = z / r and cos theta' = 1 / r:
  //   dF = z dA / (pi (u^2 + z^2 + 1)^2).
  const double cell = 2.0 / res, dA = cell * cell, pi = 3.14159265358979323846;
  double sum = 0;
  for (int j = 0; j < res; ++j)
    for (int i = 0; i < res; ++i) {
      const double x = -1 + (i + 0.5) * cell, y = -1 + (j + 0.5) * cell, q = x * x + y * y + 1;
      const double f = dA / (pi * q * q);
      topFactors_[size_t(j) * res + i] = float(f);
      sum += f;
    }
  for (int j = 0; j < half; ++j)
    for (int i = 0; i < res; ++i) {
      const double u = -1 + (i + 0.5) * cell, z = (j + 0.5) * cell, q = u * u + z * z + 1;
      const double f = z * dA / (pi * q * q);
      sideFactors_[size_t(j) * res + i] = float(f);
      sum += 4 * f;
    }
  // The midpoint sums above approximate the integral of cos theta / pi over the hemisphere
  // (= 1) only to O(1 / res^2): 1.13 at res 2, 1.0086 at 8, 1.00013 at 64. Dividing
  // by the discrete sum makes one hemicube's cells add up to exactly 1 (hemicube.h), so a
  // closed scene's form factors sum to 1 at any resolution.
  const double scale = 1.0 / sum;
  for (float& f : topFactors_) f = float(f * scale);
  for (float& f : sideFactors_) f = float(f * scale);
}

float Hemicube::cellFactor(int face, int x, int y) const {
  const auto& factors = face == 0 ? topFactors_ : sideFactors_;
  return factors[size_t(y) * resolution_ + x];
}

void Hemicube::formFactors(const Vec3f& p, const Vec3f& n, const Vec3f& up,
                           const std::vector<HemicubePolygon>& polygons, float nearDistance,
                           std::vector<float>& factors) {
  // The cube's frame: t = up made perpendicular to n (Gram-Schmidt), b = n x t.
  Vec3f t = up - n * dot(n, up), b;
  const float tl = length(t);
  if (tl > 1e-6f) {
    t = t / tl;
    b = cross(n, t);
  } else {
    orthonormalBasis(n, t, b);  // up parallel to n: any rotation about n will do
  }
  int maxId = -1;
  local_.resize(polygons.size());
  for (size_t k = 0; k < polygons.size(); ++k) {
    const HemicubePolygon& poly = polygons[k];
    LocalPolygon& lp = local_[k];
    lp.id = poly.id;
    lp.count = std::clamp(poly.count, 0, 4);
    maxId = std::max(maxId, poly.id);
    bool above = false;
    float extent = 0;
    for (int i = 0; i < lp.count; ++i) {
      const Vec3f d = poly.v[i] - p;
      lp.v[i] = {dot(d, t), dot(d, b), dot(d, n)};
      above |= lp.v[i].z >= nearDistance;
      extent = std::max(extent, maxComponent(abs(lp.v[i])));
    }
    // Newell's normal (exact for a triangle, the best fit for a slightly warped quad) and
    // the plane's offset normal . q at the centroid.
    Vec3f normal, centroid;
    for (int i = 0; i < lp.count; ++i) {
      const Vec3f& u = lp.v[i];
      const Vec3f& v = lp.v[i + 1 == lp.count ? 0 : i + 1];
      normal += Vec3f((u.y - v.y) * (u.z + v.z), (u.z - v.z) * (u.x + v.x), (u.x - v.x) * (u.y + v.y));
      centroid += u;
    }
    lp.normal = normal;
    lp.offset = lp.count > 0 ? dot(normal, centroid) / float(lp.count) : 0;
    // p (the origin) lies behind the plane when the normal points away from it.
    if (poly.oneSided && lp.offset >= 0) lp.id = -1;
    // Nothing to draw: wholly below the near plane, degenerate, or a plane through p (seen
    // edge-on, whose 1 / depth would be undefined).
    if (lp.count < 3 || !above || !(std::abs(lp.offset) > 1e-6f * length(normal) * extent)) lp.count = 0;
  }
  if (maxId >= int(factors.size()))
    throw Error("hemicube: polygon id " + std::to_string(maxId) + " but only " +
                std::to_string(factors.size()) + " form factors");
  for (int face = 0; face < 5; ++face) drawFace(face, nearDistance, factors);
}

void Hemicube::drawFace(int face, float nearDistance, std::vector<float>& factors) {
  const bool top = face == 0;
  const int width = resolution_, height = top ? resolution_ : resolution_ / 2;
  const int planes = top ? 5 : 4;
  const float half = 0.5f * float(resolution_), invHalf = 1.0f / half;
  CellRect dirty{width, height, -1, -1};

  for (const LocalPolygon& lp : local_) {
    if (lp.count == 0) continue;
    // Outcodes: a bit per frustum plane a vertex is outside. All vertices outside one
    // plane: the polygon misses the face (the cheap rejection of most polygons).
    FacePoint bufA[kMaxVertices], bufB[kMaxVertices];
    unsigned allOut = ~0u, anyOut = 0;
    for (int i = 0; i < lp.count; ++i) {
      bufA[i] = toFace(face, lp.v[i]);
      unsigned code = 0;
      for (int pl = 0; pl < planes; ++pl)
        code |= unsigned(clipDistance(pl, top, bufA[i], nearDistance) < 0) << pl;
      allOut &= code, anyOut |= code;
    }
    if (allOut != 0) continue;

    // Sutherland-Hodgman against the planes some vertex is outside of.
    FacePoint* in = bufA;
    FacePoint* out = bufB;
    int count = lp.count;
    for (int pl = 0; pl < planes && count >= 3; ++pl) {
      if (!(anyOut & (1u << pl))) continue;
      int m = 0;
      float fCur = clipDistance(pl, top, in[0], nearDistance);
      for (int i = 0; i < count; ++i) {
        const FacePoint& cur = in[i];
        const FacePoint& next = in[i + 1 == count ? 0 : i + 1];
        const float fNext = clipDistance(pl, top, next, nearDistance);
        if (fCur >= 0) out[m++] = cur;
        if (fCur >= 0 && fNext < 0) out[m++] = crossing(cur, next, fCur, fNext);
        if (fCur < 0 && fNext >= 0) out[m++] = crossing(next, cur, fNext, fCur);
        fCur = fNext;
      }
      std::swap(in, out);
      count = m;
    }
    if (count < 3) continue;

    // Project onto the image plane d = 1, in cell units: x = (a / d + 1) res / 2, and
    // y = (c / d + 1) res / 2 on the top, y = (c / d) res / 2 on a side (z in [0, 1]).
    float xs[kMaxVertices], ys[kMaxVertices];
    const float yShift = top ? 1.0f : 0.0f;
    for (int i = 0; i < count; ++i) {
      const float invD = 1.0f / in[i].d;
      xs[i] = (in[i].a * invD + 1.0f) * half;
      ys[i] = (in[i].c * invD + yShift) * half;
    }
    // 1 / depth over the image: the ray through (sa, sc) meets the plane N . q = k at
    // depth d with (N_a sa + N_c sc + N_d) d = k, so 1 / d = (N_a sa + N_c sc + N_d) / k, an
    // affine function of the screen position; with sa = x / half - 1 and sc = y / half -
    // yShift it is wx x + wy y + w0 in cell units.
    const FacePoint nf = toFace(face, lp.normal);
    const float invK = 1.0f / lp.offset;
    const float wx = nf.a * invK * invHalf, wy = nf.c * invK * invHalf;
    const float w0 = (nf.d - nf.a - nf.c * yShift) * invK;
    const CellRect r =
        rasterize(xs, ys, count, wx, wy, w0, lp.id, width, height, depth_.data(), owner_.data());
    dirty.x0 = std::min(dirty.x0, r.x0), dirty.x1 = std::max(dirty.x1, r.x1);
    dirty.y0 = std::min(dirty.y0, r.y0), dirty.y1 = std::max(dirty.y1, r.y1);
  }

  // Each covered cell adds its delta factor to its owner (runs of one owner summed in
  // double first), and the written cells are cleared for the next face.
  const float* cellFactors = top ? topFactors_.data() : sideFactors_.data();
  for (int j = dirty.y0; j <= dirty.y1; ++j) {
    const size_t row = size_t(j) * width;
    int current = -1;
    double run = 0;
    for (int i = dirty.x0; i <= dirty.x1; ++i) {
      const int o = owner_[row + i];
      if (o != current) {
        if (current >= 0) factors[current] += float(run);
        current = o, run = 0;
      }
      if (o >= 0) run += cellFactors[row + i];
      owner_[row + i] = -1;
      depth_[row + i] = 0;
    }
    if (current >= 0) factors[current] += float(run);
  }
}

}  // namespace lancer::radiosity
