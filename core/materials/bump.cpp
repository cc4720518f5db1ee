#include "core/materials/bump.h"

#include <algorithm>
#include <cmath>

#include "core/params/params.h"
#include "core/plugin/build_context.h"

namespace lancer {

namespace {

// Without a footprint (a point lookup) the difference step in (u,v).
constexpr float kPointStep = 1.0f / 2048.0f;

// The tangents to use at q: the shape's own, or a unit frame around n when it has none.
void tangents(const TextureQuery& q, const Vec3f& n, Vec3f& dpdu, Vec3f& dpdv) {
  dpdu = q.dpdu;
  dpdv = q.dpdv;
  if (lengthSquared(cross(dpdu, dpdv)) > 0) return;
  orthonormalBasis(n, dpdu, dpdv);
}

TextureQuery shifted(const TextureQuery& q, const Vec3f& dpdu, const Vec3f& dpdv, float du, float dv) {
  TextureQuery s = q;
  s.uv = {q.uv.x + du, q.uv.y + dv};
  Vec3f dp = dpdu * du + dpdv * dv;
  s.p = q.p + dp;
  s.objectP = q.objectP + q.objectVector(dp);
  return s;
}

}  // namespace

Vec3f blinnPerturbedNormal(const Vec3f& dpdu, const Vec3f& dpdv, const Vec3f& n, float dFdu, float dFdv) {
  // Q = P + F n. Q'_u x Q'_v = N + F'_u (n x P'_v) + F'_v (P'_u x n) once the F n'_u, F n'_v
  // terms are neglected (F small) and F'_u F'_v (n x n) = 0 is dropped. When P'_u x P'_v
  // points inwards, the outward normal of the displaced surface is minus that vector:
  // |N| n + side D either way.
  Vec3f N = cross(dpdu, dpdv);
  float side = dot(N, n) < 0 ? -1.0f : 1.0f;
  Vec3f D = cross(n, dpdv) * dFdu - cross(n, dpdu) * dFdv;
  return n * length(N) + D * side;
}

namespace {

// heightDerivatives along the given tangents (the shape's, or the frame standing in).
void heightDerivativesAlong(const Texture& texture, float scale, const TextureQuery& q, const Vec3f& dpdu,
                            const Vec3f& dpdv, float& dFdu, float& dFdv) {
  if (texture.scalarDerivatives(q, dFdu, dFdv)) {
    dFdu *= scale;
    dFdv *= scale;
    return;
  }
  // The step: half the pixel footprint in each parameter (the height varies below that
  // scale only as much as the filtered lookup lets it), a fixed small step without one.
  float du = 0.5f * (std::abs(q.dudx) + std::abs(q.dudy));
  float dv = 0.5f * (std::abs(q.dvdx) + std::abs(q.dvdy));
  if (!(du > 0) || !std::isfinite(du)) du = kPointStep;
  if (!(dv > 0) || !std::isfinite(dv)) dv = kPointStep;
  du = std::min(du, 0.25f);
  dv = std::min(dv, 0.25f);
  float uPlus = texture.evaluateScalar(shifted(q, dpdu, dpdv, du, 0));
  float uMinus = texture.evaluateScalar(shifted(q, dpdu, dpdv, -du, 0));
  float vPlus = texture.evaluateScalar(shifted(q, dpdu, dpdv, 0, dv));
  float vMinus = texture.evaluateScalar(shifted(q, dpdu, dpdv, 0, -dv));
  dFdu = scale * (uPlus - uMinus) / (2 * du);
  dFdv = scale * (vPlus - vMinus) / (2 * dv);
}

}  // namespace

void heightDerivatives(const Texture& texture, float scale, const TextureQuery& q, float& dFdu, float& dFdv) {
  Vec3f dpdu, dpdv;
  tangents(q, q.n, dpdu, dpdv);
  heightDerivativesAlong(texture, scale, q, dpdu, dpdv, dFdu, dFdv);
}

Vec3f NormalPerturbation::apply(const TextureQuery& q, const Vec3f& n) const {
  Vec3f dpdu, dpdv;
  tangents(q, n, dpdu, dpdv);
  Vec3f m;
  if (kind == Kind::Height) {
    float dFdu, dFdv;
    heightDerivativesAlong(*texture, scale, q, dpdu, dpdv, dFdu, dFdv);
    // The shading normal may differ from the direction of P'_u x P'_v (interpolated
    // normals): it is the one perturbed, with the tangent plane's |N|.
    m = blinnPerturbedNormal(dpdu, dpdv, n, dFdu, dFdv);
  } else {
    // Tangent space: T along P'_u in the tangent plane, B = n x T (towards P'_v for a
    // right-handed parameterisation, away from it otherwise, so that +y follows +v).
    Color c = texture->evaluate(q);
    Vec3f local{(2 * c.x - 1) * scale, (2 * c.y - 1) * scale, 2 * c.z - 1};
    Vec3f t = dpdu - n * dot(n, dpdu);
    if (!(lengthSquared(t) > 0)) {
      Vec3f unused;
      orthonormalBasis(n, t, unused);
    }
    t = normalize(t);
    Vec3f b = cross(n, t);
    if (dot(b, dpdv) < 0) b = -b;
    m = t * local.x + b * local.y + n * local.z;
  }
  float len = length(m);
  if (!(len > 0) || !std::isfinite(len) || dot(m, n) <= 0)
    return n;  // a normal map pointing inwards: ignored
  return m / len;
}

NormalPerturbation readNormalPerturbation(const Params& params, BuildContext& context) {
  NormalPerturbation out;
  bool bump = params.has("bump"), normalMap = params.has("normal_map");
  if (bump && normalMap) params.fail("normal_map", "a material takes either bump or normal_map, not both");
  if (!bump && !normalMap) return out;
  std::string key = bump ? "bump" : "normal_map";
  Params p = params.object(key);
  std::string name = p.string("texture");
  out.texture = context.texture(p, "texture", name);
  out.textureName = name;
  out.kind = bump ? NormalPerturbation::Kind::Height : NormalPerturbation::Kind::NormalMap;
  out.scale = float(p.number("scale", 1.0));
  if (!std::isfinite(out.scale)) p.fail("scale", "expected a finite number");
  out.shadowing = p.boolean("shadowing", true);
  p.finish();
  return out;
}

}  // namespace lancer
