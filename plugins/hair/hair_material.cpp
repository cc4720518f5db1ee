// "hair": the energy-conserving fibre scattering of Chiang, Bitterli, Tappan and Burley
// 2016 ("A Practical and Controllable Hair and Fur Model for Production Path Tracing"),
// for strands (Embree round curves, core/geometry/curves.h). The maths is in
// hair_scattering.h; docs/hair_bsdf.md is the user's page.
//
//   {"type": "hair", "eumelanin": 1.3}                          brown (the default)
//   {"type": "hair", "eumelanin": 0.3, "pheomelanin": 0.6}      blond with red
//   {"type": "hair", "color": [0.6, 0.35, 0.2], "beta_m": 0.25, "beta_n": 0.4}
//   {"type": "hair", "color": {"texture": "strand_colour"}}    per strand (texture "attribute")
//   {"type": "hair", "sigma_a": [0.06, 0.1, 0.2], "alpha": 3, "eta": 1.55}
//
// Keys:
//   The absorption inside the fibre, one of three ways (at most one; by default
//   eumelanin 1.3, a brown):
//     sigma_a       the absorption coefficient per channel, in units of the inverse fibre
//                   radius (the paper's and pbrt's: the fibre has radius 1, and a ray that
//                   enters at offset h travels 2 cos(gamma_t) / cos(theta_t) per segment
//                   inside, sin(gamma_t) = h / eta', theta_t the refracted longitude).
//                   Colour or texture, >= 0.
//     color         a reflectance-like colour in [0, 1] (or a texture), inverted to sigma_a
//                   by the paper's fit sigma_a = (ln(color) / D(beta_n))^2.
//     eumelanin, pheomelanin
//                   melanin concentrations (numbers or textures, >= 0, either or both; the
//                   other is 0): sigma_a = eumelanin (0.419, 0.697, 1.37)
//                   + pheomelanin (0.187, 0.4, 1.05).
//   beta_m    longitudinal roughness in (0, 1], default 0.3
//   beta_n    azimuthal roughness in (0, 1], default 0.3
//   alpha     the tilt of the cuticle scales in degrees, default 2 (in [-90, 90]); the
//             highlights shift along the strand towards its root (the start of the curve's
//             parameter u) for alpha > 0
//   eta       the fibre's index of refraction relative to the outside, > 1, default 1.55
//   name      as every material.
// The surface keys of other materials (emission, transparency, bump, normal_map and the
// cut-out `alpha`) are not taken: a fibre is thinner than a pixel, and `alpha` is the
// paper's scale tilt here.
//
// How it meets the integrators (Material::fiber): S(wo, wi), the fibre's scattering per
// solid angle of wi, already holds its projection factor (its M_p are normalised against
// cos(theta_i) d(theta_i)), and the integrators multiply eval() by |n . wi|, so
//   eval(wo, wi) = brdf(wo, wi) = S(wo, wi) / |n . wi|,
//   sample(): weight = S / pdf = eval |n . wi| / pdf, pdf in solid angle over the sphere.
// Under whitted the same brdf() lights the fibre from every side; diffuse() is the ambient
// factor.
#include <cmath>
#include <string>

#include "core/materials/material.h"
#include "core/plugin/build_context.h"
#include "core/plugin/registry.h"
#include "plugins/hair/hair_scattering.h"

namespace lancer {

namespace {

using namespace hair;

// The fibre's local frame at a shading point (hair_scattering.h): x the unit tangent, z the
// direction of wo's component across the fibre, y = x cross z, and h the offset along y.
//
// At a curve hit (curves.h) dpdu = c'(u) and dpdv = b r with b = (d x c') / |d x c'|, d the
// ray's direction, -wo. Then x cross z = T x (-d_perp / |d_perp|) = b: y is b, along which
// the curve measures h, so h is the curve's uv.y. When the geometry reports the opposite
// b (dpdv . y < 0: a mirrored instance, or a shape with another convention), the offset
// along y is -h. Degenerate input falls back without NaN:
//   dpdu zero or not finite: T = b x n (b and n are both perpendicular to the tangent), or
//                            any direction perpendicular to n;
//   wo along the tangent:    z from n's component across T, or any perpendicular to T
//                            (wo then has no azimuth; phi_o is arbitrary and unused).
struct FiberFrame {
  Vec3f x, y, z;
  float h = 0;

  explicit FiberFrame(const ShadingContext& sc) {
    const Vec3f& dpdu = sc.texture.dpdu;
    const Vec3f& dpdv = sc.texture.dpdv;
    float lu = length(dpdu);
    if (lu > 0 && std::isfinite(lu)) {
      x = dpdu / lu;
    } else {
      Vec3f t = cross(dpdv, sc.n);
      float lt = length(t);
      if (lt > 0 && std::isfinite(lt)) {
        x = t / lt;
      } else {
        Vec3f s;
        orthonormalBasis(sc.n, x, s);
      }
    }
    z = across(sc.wo);
    if (lengthSquared(z) < 1e-12f) z = across(sc.n);
    if (lengthSquared(z) < 1e-12f) {
      Vec3f s;
      orthonormalBasis(x, z, s);
    } else {
      z = normalize(z);
    }
    y = cross(x, z);
    h = std::clamp(sc.texture.uv.y, -1.0f, 1.0f);
    if (!std::isfinite(h)) h = 0;
    if (dot(dpdv, y) < 0) h = -h;
  }

  Vec3f across(const Vec3f& w) const { return w - x * dot(w, x); }
  Vec3f toLocal(const Vec3f& w) const { return {dot(w, x), dot(w, y), dot(w, z)}; }
  Vec3f toWorld(const Vec3f& w) const { return x * w.x + y * w.y + z * w.z; }
};

class HairMaterial final : public Material {
 public:
  HairMaterial(const Params& params, BuildContext& context) {
    fiber = true;
    name = params.string("name", "");
    double betaM = readUnitInterval(params, "beta_m");
    betaN_ = readUnitInterval(params, "beta_n");
    roughness_ = FiberRoughness(betaM, betaN_, readTilt(params));
    eta_ = float(params.number("eta", 1.55));
    if (!(eta_ > 1))
      params.fail("eta",
                  "expected a number greater than 1 (the fibre's index relative to the outside), got " +
                      describeJson(params.raw("eta")));

    // The absorption: one parameterisation of three.
    bool hasSigma = params.has("sigma_a"), hasColor = params.has("color");
    bool hasMelanin = params.has("eumelanin") || params.has("pheomelanin");
    if (int(hasSigma) + int(hasColor) + int(hasMelanin) > 1)
      params.fail(hasMelanin ? (params.has("eumelanin") ? "eumelanin" : "pheomelanin") : "color",
                  "give one of sigma_a, color, or eumelanin and pheomelanin (the absorption three ways), "
                  "not several");
    if (hasSigma) {
      kind_ = Absorption::SigmaA;
      sigmaA_ = readColorInput(params, "sigma_a", Color(0.f), context);
    } else if (hasColor) {
      kind_ = Absorption::Colour;
      color_ = readColorInput(params, "color", Color(0.5f), context);
      if (!color_.texture) {
        const char* channel[] = {"red", "green", "blue"};
        for (int i = 0; i < 3; ++i)
          if (color_.value[i] > 1.0f + 1e-6f)
            params.fail("color", "exceeds 1 in the " + std::string(channel[i]) + " channel (" +
                                     std::to_string(color_.value[i]) + "): it is a reflectance");
      }
    } else {
      kind_ = Absorption::Melanin;
      eumelanin_ = readScalarInput(params, "eumelanin", hasMelanin ? 0.0 : 1.3, false, context);
      pheomelanin_ = readScalarInput(params, "pheomelanin", 0.0, false, context);
    }
    varies_ = sigmaA_.texture || color_.texture || eumelanin_.texture || pheomelanin_.texture;
    if (!varies_) constantSigmaA_ = sigmaAAt(TextureQuery());
  }

  // The model reads the fibre's tangent (dpdu), its across direction (dpdv) and the offset
  // h (uv.y) from the texture query, which the renderer fills only when the scene's
  // analysis runs textures: so this material always asks for them.
  bool usesTextures() const override { return true; }
  // No declareEffects of its own: no delta lobes (the "reflection" or "refraction" that
  // dielectric and conductor request); Material::declareEffects requests "textures"
  // through usesTextures().

  Color brdf(const ShadingContext& sc, const Vec3f& wi) const override { return eval(sc, wi); }

  Color eval(const ShadingContext& sc, const Vec3f& wi) const override {
    float cosN = std::abs(dot(sc.n, wi));
    if (!(cosN > 0)) return Color(0.f);
    FiberFrame frame(sc);
    FiberScattering s = scattering(sc, frame);
    return s.eval(frame.toLocal(wi)) / cosN;
  }

  float pdf(const ShadingContext& sc, const Vec3f& wi) const override {
    FiberFrame frame(sc);
    return float(scattering(sc, frame).pdf(frame.toLocal(wi)));
  }

  bool sample(const ShadingContext& sc, float uLobe, Vec2f u, BsdfSample& out) const override {
    FiberFrame frame(sc);
    FiberScattering s = scattering(sc, frame);
    Vec3f local;
    if (!s.sample(uLobe, u, local)) return false;
    out.wi = normalize(frame.toWorld(local));
    // pdf and S of the direction returned (as pdf() and eval() will see it), and the weight
    // S / pdf: eval |n . wi| / pdf without the round trip through |n . wi|.
    Vec3f back = frame.toLocal(out.wi);
    double pdf = s.pdf(back);
    if (!(pdf > 0)) return false;
    out.pdf = float(pdf);
    out.weight = s.eval(back) / out.pdf;
    out.delta = false;
    out.transmission = dot(out.wi, sc.ng) < 0;
    out.etaScale = 1;
    return !isBlack(out.weight) && isFinite(out.weight);
  }

  // The ambient factor and the albedo AOV: the colour that the paper's inversion maps to
  // this sigma_a, c = exp(-D(beta_n) sqrt(sigma_a)) (the `color` itself when it was given);
  // for a lossless fibre white.
  Color diffuse(const ShadingContext& sc) const override {
    if (kind_ == Absorption::Colour) return clampColor(color_.eval(sc.texture));
    return colorFromSigmaA(sigmaAAt(sc.texture), betaN_);
  }

 private:
  enum class Absorption { SigmaA, Colour, Melanin };

  static double readUnitInterval(const Params& params, const char* key) {
    double b = params.number(key, 0.3);
    if (!(b > 0 && b <= 1))
      params.fail(key, "expected a number in (0, 1], got " + describeJson(params.raw(key)));
    return b;
  }
  static double readTilt(const Params& params) {
    double a = params.number("alpha", 2.0);
    if (a < -90 || a > 90)
      params.fail("alpha",
                  "expected a number in [-90, 90] (degrees), got " + describeJson(params.raw("alpha")));
    return a * kPiD / 180;
  }
  static Color clampColor(const Color& c) {
    return {std::clamp(c.x, 0.0f, 1.0f), std::clamp(c.y, 0.0f, 1.0f), std::clamp(c.z, 0.0f, 1.0f)};
  }

  // sigma_a at the point: the constant, or from the textures at each evaluation.
  Color sigmaAAt(const TextureQuery& q) const {
    switch (kind_) {
      case Absorption::SigmaA:
        return max(sigmaA_.eval(q), Color(0.f));
      case Absorption::Colour:
        return sigmaAFromColor(clampColor(color_.eval(q)), betaN_);
      case Absorption::Melanin:
        return sigmaAFromMelanin(std::max(0.0f, eumelanin_.eval(q)), std::max(0.0f, pheomelanin_.eval(q)));
    }
    return Color(0.f);
  }

  FiberScattering scattering(const ShadingContext& sc, const FiberFrame& frame) const {
    Color sigmaA = varies_ ? sigmaAAt(sc.texture) : constantSigmaA_;
    return FiberScattering(roughness_, eta_, sigmaA, frame.h, frame.toLocal(sc.wo));
  }

  FiberRoughness roughness_{0.3, 0.3, 0};
  double betaN_ = 0.3;
  float eta_ = 1.55f;
  Absorption kind_ = Absorption::Melanin;
  ColorInput sigmaA_, color_;
  ScalarInput eumelanin_, pheomelanin_;
  bool varies_ = false;
  Color constantSigmaA_;
};

}  // namespace

LANCER_REGISTER_TYPE(Material, "hair", [](const Params& p, BuildContext& c) -> std::unique_ptr<Material> {
  return std::make_unique<HairMaterial>(p, c);
});

}  // namespace lancer
