// The GGX (Trowbridge-Reitz) microfacet distribution with Smith's separable masking,
// isotropic, in a local frame with +z the normal. Used by the rough `conductor`.
//   D(h)  = 1 / (pi a^2 cos^4(theta_h) (1 + tan^2(theta_h) / a^2)^2)
//   G1(w) = 2 / (1 + sqrt(1 + a^2 tan^2(theta_w)))
//   G     = G1(wo) G1(wi)      (separable, as Mitsuba's roughconductor)
// Sampling draws the visible normals of wo exactly (Heitz 2018), density
//   D_wo(h) = G1(wo) max(0, wo.h) D(h) / cos(theta_o),
// so that a sample's weight f cos / pdf is F(wo.h) G1(wi): only the masking of the
// outgoing direction and the Fresnel factor remain. Single scattering loses the energy
// that real microsurfaces return after several bounces: 1 - E(mu) (see docs/path_tracing.md).
#pragma once
#include <cmath>

#include "core/math/vec.h"

namespace lancer {

struct Ggx {
  float alpha;

  float d(const Vec3f& h) const {
    float c = h.z;
    if (c <= 0) return 0;
    float c2 = c * c, a2 = alpha * alpha;
    float t = c2 * (a2 - 1) + 1;  // D = a^2 / (pi (cos^2 (a^2 - 1) + 1)^2), the same D without tan
    return a2 / (kPi * t * t);
  }

  float g1(const Vec3f& w, const Vec3f& h) const {
    if (dot(w, h) * w.z <= 0) return 0;
    float c2 = w.z * w.z;
    if (c2 >= 1) return 1;
    float tan2 = (1 - c2) / c2;
    return 2 / (1 + std::sqrt(1 + alpha * alpha * tan2));
  }

  // The density of the half vector h when drawn as a visible normal of wo.
  float pdfVisible(const Vec3f& wo, const Vec3f& h) const {
    if (wo.z <= 0) return 0;
    float oh = dot(wo, h);
    if (oh <= 0) return 0;
    return g1(wo, h) * oh * d(h) / wo.z;
  }

  // Heitz 2018, "Sampling the GGX distribution of visible normals".
  Vec3f sampleVisible(const Vec3f& wo, Vec2f u) const {
    Vec3f vh = normalize(Vec3f(alpha * wo.x, alpha * wo.y, wo.z));
    float lensq = vh.x * vh.x + vh.y * vh.y;
    Vec3f t1 = lensq > 0 ? Vec3f(-vh.y, vh.x, 0) / std::sqrt(lensq) : Vec3f(1, 0, 0);
    Vec3f t2 = cross(vh, t1);
    float r = std::sqrt(u.x), phi = 2 * kPi * u.y;
    float p1 = r * std::cos(phi), p2 = r * std::sin(phi);
    float s = 0.5f * (1 + vh.z);
    p2 = (1 - s) * std::sqrt(std::max(0.0f, 1 - p1 * p1)) + s * p2;
    Vec3f nh = t1 * p1 + t2 * p2 + vh * std::sqrt(std::max(0.0f, 1 - p1 * p1 - p2 * p2));
    return normalize(Vec3f(alpha * nh.x, alpha * nh.y, std::max(1e-6f, nh.z)));
  }
};

}  // namespace lancer
