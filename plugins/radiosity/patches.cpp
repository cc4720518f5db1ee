#include "plugins/radiosity/patches.h"

#include <algorithm>
#include <cmath>

#include "core/geometry/triangle_mesh.h"
#include "core/scene/scene.h"

namespace lancer::radiosity {

float Patch::jacobian(float s, float t) const {
  // dp/ds and dp/dt of the bilinear map.
  Vec3f ds = (c[1] - c[0]) * (1 - t) + (c[2] - c[3]) * t;
  Vec3f dt = (c[3] - c[0]) * (1 - s) + (c[2] - c[1]) * s;
  return length(cross(ds, dt));
}

Vec2f Patch::inverse(const Vec3f& p) const {
  // Newton's method on p(s, t) = p in the patch's plane, in double. The Jacobian's
  // columns are dp/ds and dp/dt; the 2x2 system is solved in the least-squares sense
  // (normal equations), which is exact for points on the plane.
  auto d = [](const Vec3f& v) { return Vec3d(v.x, v.y, v.z); };
  const Vec3d q = d(p), a = d(c[0]), b = d(c[1]), cc = d(c[2]), e = d(c[3]);
  double s = 0.5, t = 0.5;
  for (int iteration = 0; iteration < 8; ++iteration) {
    Vec3d x = a * ((1 - s) * (1 - t)) + b * (s * (1 - t)) + cc * (s * t) + e * ((1 - s) * t);
    Vec3d r = q - x;
    Vec3d ds = (b - a) * (1 - t) + (cc - e) * t;
    Vec3d dt = (e - a) * (1 - s) + (cc - b) * s;
    double m00 = dot(ds, ds), m01 = dot(ds, dt), m11 = dot(dt, dt);
    double r0 = dot(ds, r), r1 = dot(dt, r);
    double det = m00 * m11 - m01 * m01;
    if (!(std::abs(det) > 0)) break;
    double dS = (m11 * r0 - m01 * r1) / det, dT = (m00 * r1 - m01 * r0) / det;
    s += dS;
    t += dT;
    if (std::abs(dS) + std::abs(dT) < 1e-9) break;
  }
  if (!std::isfinite(s) || !std::isfinite(t)) s = t = 0.5;
  return Vec2f(float(std::clamp(s, 0.0, 1.0)), float(std::clamp(t, 0.0, 1.0)));
}

float Mesh::edgeLength(const Element& e, int axis) const {
  const Patch& p = patches[e.patch];
  float sm = 0.5f * (e.s0 + e.s1), tm = 0.5f * (e.t0 + e.t1);
  return axis == 0 ? length(p.at(e.s1, tm) - p.at(e.s0, tm)) : length(p.at(sm, e.t1) - p.at(sm, e.t0));
}

void Mesh::place(Element& e) const {
  const Patch& p = patches[e.patch];
  Vec3f c0 = e.corner(p, 0), c1 = e.corner(p, 1), c2 = e.corner(p, 2), c3 = e.corner(p, 3);
  // A planar quad's area is half the cross product of its diagonals; its centroid, the
  // area-weighted mean of the centroids of the two triangles on one diagonal.
  e.area = 0.5f * length(cross(c2 - c0, c3 - c1));
  float a0 = 0.5f * length(cross(c1 - c0, c2 - c0)), a1 = 0.5f * length(cross(c2 - c0, c3 - c0));
  e.centre = a0 + a1 > 0 ? ((c0 + c1 + c2) * a0 + (c0 + c2 + c3) * a1) / (3 * (a0 + a1))
                         : (c0 + c1 + c2 + c3) * 0.25f;
  e.emission = p.emission;
}

uint32_t Mesh::split(uint32_t index) {
  Element parent = elements[index];
  int axis = edgeLength(parent, 0) >= edgeLength(parent, 1) ? 0 : 1;
  Element a = parent, b = parent;
  a.child = b.child = -1;
  a.depth = b.depth = uint8_t(std::min(255, parent.depth + 1));
  a.gathered = b.gathered = Color(0.f);  // radiosity, reflectance and direct light: the parent's
  if (axis == 0) {
    a.s1 = b.s0 = 0.5f * (parent.s0 + parent.s1);
  } else {
    a.t1 = b.t0 = 0.5f * (parent.t0 + parent.t1);
  }
  place(a);
  place(b);
  uint32_t first = uint32_t(elements.size());
  elements.push_back(a);
  elements.push_back(b);
  elements[index].child = int32_t(first);
  elements[index].axis = uint8_t(axis);
  return first;
}

void Mesh::subdivide(uint32_t e, float size) {
  if (!(size > 0)) return;
  std::vector<uint32_t> stack{e};
  while (!stack.empty()) {
    uint32_t i = stack.back();
    stack.pop_back();
    if (!elements[i].leaf()) {
      stack.push_back(uint32_t(elements[i].child));
      stack.push_back(uint32_t(elements[i].child + 1));
      continue;
    }
    // The depth cap keeps a degenerate sliver from splitting for ever (2^40 is far below
    // any element a float can place).
    if (std::max(edgeLength(elements[i], 0), edgeLength(elements[i], 1)) <= size || elements[i].depth >= 40)
      continue;
    uint32_t first = split(i);
    stack.push_back(first);
    stack.push_back(first + 1);
  }
}

uint32_t Mesh::leafAt(uint32_t e, float s, float t) const {
  while (!elements[e].leaf()) {
    const Element& n = elements[e];
    bool second = n.axis == 0 ? s >= 0.5f * (n.s0 + n.s1) : t >= 0.5f * (n.t0 + n.t1);
    e = uint32_t(n.child) + (second ? 1 : 0);
  }
  return e;
}

std::vector<uint32_t> Mesh::leaves() const {
  std::vector<uint32_t> out;
  for (const Patch& p : patches) {
    std::vector<uint32_t> stack{p.root};
    while (!stack.empty()) {
      uint32_t i = stack.back();
      stack.pop_back();
      if (elements[i].leaf()) {
        out.push_back(i);
      } else {
        stack.push_back(uint32_t(elements[i].child + 1));
        stack.push_back(uint32_t(elements[i].child));
      }
    }
  }
  return out;
}

Color reflectanceAt(const Scene& scene, const Patch& patch, const Vec3f& p) {
  const SceneObject& object = scene.objects[patch.object];
  const Material& m = *object.material;
  ShadingContext sc;
  sc.p = p;
  sc.n = sc.ng = sc.texture.n = patch.normal;
  sc.wo = patch.normal;
  if (m.usesTextures()) {
    // The texture query of the point as a hit would give it: (u, v) and the object-space
    // point from the mesh triangle that holds it.
    const TriangleMesh* mesh = object.shape->triangleMesh();
    Vec2f st = patch.inverse(p);
    int slot = patch.triangle || st.x >= st.y ? 0 : 1;  // triangle (c0,c1,c2) lies below the diagonal s = t
    uint32_t tri = patch.triangles[slot] == kNoTriangle ? patch.triangles[0] : patch.triangles[slot];
    const uint32_t* v = mesh->triangle(tri);
    Vec3f a = mesh->position(v[0]), e1 = mesh->position(v[1]) - a, e2 = mesh->position(v[2]) - a;
    // Barycentrics of p in the triangle (least squares in its plane).
    Vec3f d = p - a;
    float d00 = dot(e1, e1), d01 = dot(e1, e2), d11 = dot(e2, e2), d20 = dot(d, e1), d21 = dot(d, e2);
    float det = d00 * d11 - d01 * d01;
    float b1 = det != 0 ? (d11 * d20 - d01 * d21) / det : 0,
          b2 = det != 0 ? (d00 * d21 - d01 * d20) / det : 0;
    Ray ray;
    ray.origin = p + patch.normal;
    ray.direction = -patch.normal;
    RayHit rh;
    rh.primId = tri;
    rh.u = b1;
    rh.v = b2;
    SurfaceHit hit = mesh->surfaceHit(ray, rh);
    sc.texture.p = hit.p;
    sc.texture.objectP = hit.objectP;
    sc.texture.uv = hit.uv;
    sc.texture.objectN = object.hasTransform ? normalize(object.normalToObject(patch.normal)) : patch.normal;
    sc.texture.toObject = object.hasTransform ? &object.vectorToObject : nullptr;
    sc.texture.shape = object.shape.get();
    sc.texture.primId = tri;
  } else {
    sc.texture.p = sc.texture.objectP = p;
  }
  Color rho = m.diffuse(sc);
  return Color(std::clamp(rho.x, 0.0f, 1.0f), std::clamp(rho.y, 0.0f, 1.0f), std::clamp(rho.z, 0.0f, 1.0f));
}

namespace {

// Rotates triangle (a, b, c) so that its edge (r -> p) in winding order is the one it
// shares with `other`: returns the rotation k (p = v[k], q = v[k+1], r = v[k+2]) and the
// vertex of `other` off that edge, or -1 when they share no edge in opposite directions.
int sharedEdge(const uint32_t* tri, const uint32_t* other, uint32_t& far) {
  for (int k = 0; k < 3; ++k) {
    uint32_t p = tri[k], r = tri[(k + 2) % 3];
    // The other triangle runs p -> r (the opposite way) when it is consistently wound.
    for (int m = 0; m < 3; ++m) {
      if (other[m] == p && other[(m + 1) % 3] == r) {
        far = other[(m + 2) % 3];
        return k;
      }
    }
  }
  return -1;
}

bool convexPlanarQuad(const Vec3f c[4], const Vec3f& n) {
  for (int k = 0; k < 4; ++k) {
    Vec3f e0 = c[(k + 1) % 4] - c[k], e1 = c[(k + 2) % 4] - c[(k + 1) % 4];
    Vec3f turn = cross(e0, e1);
    float len = length(turn);
    // Each corner turns the same way as the normal, and the quad is flat to 1e-4 of the
    // turn (two coplanar triangles of a mesh file agree to rounding).
    if (!(dot(turn, n) > 0.9999f * len)) return false;
  }
  return true;
}

bool bakes(const Material& m) {
  if (m.nullSurface) return false;
  return !isBlack(m.emission) || maxComponent(m.diffuse(ShadingContext{})) > 0 || m.usesTextures();
}

}  // namespace

Mesh buildMesh(const Scene& scene, const MeshingOptions& options) {
  Mesh mesh;
  mesh.frontPatch.resize(scene.objects.size());
  mesh.backPatch.resize(scene.objects.size());
  mesh.triangleSlot.resize(scene.objects.size());
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    const SceneObject& object = scene.objects[o];
    if (object.type == "instance") {
      mesh.notes.push_back("'" + object.name + "' is an instance: its surfaces are not baked");
      continue;
    }
    const TriangleMesh* tm = object.shape ? object.shape->triangleMesh() : nullptr;
    if (!tm) {
      mesh.notes.push_back("'" + object.name + "' (" + object.shape->describe() +
                           ") is not a triangle mesh: it is not baked, and it shadows only traced rays");
      continue;
    }
    const Material& m = *object.material;
    if (!bakes(m)) {
      if (!m.nullSurface) {
        for (size_t t = 0; t < tm->triangleCount(); ++t) {
          const uint32_t* v = tm->triangle(uint32_t(t));
          mesh.occluders.push_back({{tm->position(v[0]), tm->position(v[1]), tm->position(v[2])}});
        }
        mesh.notes.push_back("'" + object.name +
                             "' reflects nothing diffusely: it is not baked, but it shadows");
      }
      continue;
    }
    const size_t n = tm->triangleCount();
    mesh.frontPatch[o].assign(n, kNoTriangle);
    mesh.triangleSlot[o].assign(n, 0);
    if (options.twoSided) mesh.backPatch[o].assign(n, kNoTriangle);
    const Color exitance = m.emission * kPi;
    for (size_t t = 0; t < n; ++t) {
      const uint32_t* a = tm->triangle(uint32_t(t));
      Vec3f na = cross(tm->position(a[1]) - tm->position(a[0]), tm->position(a[2]) - tm->position(a[0]));
      if (!(length(na) > 0)) continue;  // degenerate: no area, no patch
      na = normalize(na);
      Patch patch;
      patch.object = uint32_t(o);
      patch.normal = na;
      bool merged = false;
      if (t + 1 < n) {
        const uint32_t* b = tm->triangle(uint32_t(t + 1));
        uint32_t far = 0;
        int k = sharedEdge(a, b, far);
        if (k >= 0) {
          Vec3f c[4] = {tm->position(a[k]), tm->position(a[(k + 1) % 3]), tm->position(a[(k + 2) % 3]),
                        tm->position(far)};
          if (convexPlanarQuad(c, na)) {
            std::copy(c, c + 4, patch.c);
            patch.triangles[0] = uint32_t(t);
            patch.triangles[1] = uint32_t(t + 1);
            // Triangle t's vertex j is corner (j - k) mod 3; triangle t+1 holds p (c0),
            // r (c2) and far (c3).
            for (int j = 0; j < 3; ++j) {
              patch.cornerOf[0][(k + j) % 3] = uint8_t(j);
              patch.cornerOf[1][j] = b[j] == a[k] ? 0 : b[j] == far ? 3 : 2;
            }
            merged = true;
          }
        }
      }
      if (!merged) {
        patch.triangle = true;
        patch.c[0] = tm->position(a[0]);
        patch.c[1] = tm->position(a[1]);
        patch.c[2] = patch.c[3] = tm->position(a[2]);
        patch.triangles[0] = uint32_t(t);
      }
      patch.emission = exitance;
      Element root;
      root.patch = uint32_t(mesh.patches.size());
      mesh.patches.push_back(patch);
      mesh.place(root);
      mesh.patches.back().area = root.area;
      mesh.totalArea += root.area;
      root.reflectance = reflectanceAt(scene, mesh.patches.back(), root.centre);
      mesh.patches.back().root = uint32_t(mesh.elements.size());
      mesh.elements.push_back(root);
      uint32_t index = uint32_t(mesh.patches.size() - 1);
      for (int slot = 0; slot < (merged ? 2 : 1); ++slot) {
        mesh.frontPatch[o][t + slot] = index;
        mesh.triangleSlot[o][t + slot] = uint8_t(slot);
      }
      if (options.twoSided) {
        // The back: the same corners mirrored (c1 <-> c3 reverses the winding), its
        // triangles' vertices renumbered to match.
        Patch back = mesh.patches.back();
        std::swap(back.c[1], back.c[3]);
        if (back.triangle) {  // keep the collapsed corner last: (c0, c2, c1) with c3 = c1
          back.c[1] = patch.c[2];
          back.c[2] = back.c[3] = patch.c[1];
        }
        for (int s = 0; s < 2; ++s)
          for (int j = 0; j < 3; ++j) {
            uint8_t& corner = back.cornerOf[s][j];
            corner = back.triangle ? (corner == 1   ? 2
                                      : corner == 2 ? 1
                                                    : corner)
                                   : (corner == 1   ? 3
                                      : corner == 3 ? 1
                                                    : corner);
          }
        back.normal = -patch.normal;
        Element backRoot = root;
        backRoot.patch = uint32_t(mesh.patches.size());
        back.root = uint32_t(mesh.elements.size());
        mesh.patches.push_back(back);
        mesh.place(backRoot);
        mesh.elements.push_back(backRoot);
        mesh.totalArea += backRoot.area;
        for (int slot = 0; slot < (merged ? 2 : 1); ++slot) mesh.backPatch[o][t + slot] = backRoot.patch;
      }
      if (merged) ++t;
    }
  }
  for (const Patch& p : mesh.patches) {
    size_t before = mesh.elements.size();
    mesh.subdivide(p.root, options.elementSize);
    for (size_t e = before; e < mesh.elements.size(); ++e)
      mesh.elements[e].reflectance = reflectanceAt(scene, p, mesh.elements[e].centre);
  }
  return mesh;
}

}  // namespace lancer::radiosity
