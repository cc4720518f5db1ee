// The fibre scattering model of Chiang, Bitterli, Tappan and Burley 2016, "A Practical and
// Controllable Hair and Fur Model for Production Path Tracing" (and pbrt-v4's book, 9.9):
// the maths, apart from lancer's Material plumbing (hair_material.cpp), so that the tests
// can reach each factor.
//
// The local frame of a fibre (FiberFrame in hair_material.cpp builds it from the hit):
//   x  the fibre's unit tangent,
//   z  the component of wo perpendicular to x, normalised: wo lies in the (x, z) plane,
//   y  = x cross z, the direction across the fibre along which the offset h is measured.
// A direction w has the longitudinal angle theta (from the normal plane, in [-pi/2, pi/2])
// and the azimuth phi (in the normal plane, from y towards z):
//   sin(theta) = w.x,   cos(theta) = sqrt(1 - w.x^2),   phi = atan2(w.z, w.y),
// so wo has phi_o = pi/2. A ray from wo meets the fibre (radius 1 in these units) at
// (y, z) = (h, sqrt(1 - h^2)) of its normal plane: gamma_o = asin(h) is the angle between
// the surface normal there and wo's projection.
//
// The scattering function is a sum over the number p of internal path segments:
//   S(wo, wi) = sum_{p=0}^{2} M_p(theta_i, theta_o) A_p(theta_o, h) N_p(phi; h, theta_o)
//             + M_3(theta_i, theta_o) A_3 / (2 pi),
// p = 0 the reflection R, 1 the transmission TT, 2 TRT; the residual term gathers p >= 3
// with a uniform azimuth. S is a density with respect to the solid angle of wi: M_p is
// normalised against cos(theta_i) d(theta_i), and d(omega_i) = cos(theta_i) d(theta_i)
// d(phi_i), so for a lossless fibre (sigma_a = 0) the A_p sum to 1 and the integral of S
// over the sphere is exactly 1 (the white furnace). The light leaving is
// L_o(wo) = integral of S(wo, wi) L_i(wi) d(omega_i): S already holds the fibre's own
// projection factor. lancer's integrators multiply a material's eval() by |n . wi|, so
// HairMaterial::eval returns S / |n . wi| (pbrt-v4 divides by |cos theta_i| of its shading
// frame for the same reason).
#pragma once
#include <algorithm>
#include <cmath>

#include "core/materials/material.h"
#include "core/math/vec.h"

namespace lancer::hair {

constexpr int kPMax = 3;  // lobes 0, 1, 2 explicit, 3 the residual p >= 3
constexpr double kPiD = 3.14159265358979323846;

inline double safeSqrt(double x) {
  return std::sqrt(std::max(0.0, x));
}

// log I_0(x) for x >= 0, I_0 the modified Bessel function of the first kind, order 0.
// The longitudinal lobes need it at x = cos(theta_i) cos(theta_o) / v, up to 1 / v = 600
// for the smoothest fibres (beta_m = 0.1 gives v = 0.0066, and v / 4 for TT), far beyond
// where I_0 fits in a float, hence the logarithm.
//   x <= 15: the power series I_0(x) = sum_k (x/2)^(2k) / (k!)^2, summed until its terms
//            no longer change the sum (at most 60 of them; at x = 15 about 35).
//   x > 15:  the asymptotic expansion
//            I_0(x) ~ e^x / sqrt(2 pi x) (1 + 1/(8x) + 9/(2 (8x)^2) + 225/(6 (8x)^3)
//                                          + 11025/(24 (8x)^4)),
//            whose first omitted term is below 6e-8 there.
inline double logI0(double x) {
  if (x <= 15) {
    double q = 0.25 * x * x, term = 1, sum = 1;
    for (int k = 1; k < 60; ++k) {
      term *= q / (double(k) * k);
      sum += term;
      if (term < 1e-17 * sum) break;
    }
    return std::log(sum);
  }
  double t = 1 / (8 * x);
  double series = 1 + t * (1 + t * (4.5 + t * (37.5 + t * 459.375)));
  return x - 0.5 * std::log(2 * kPiD * x) + std::log(series);
}

// The longitudinal variance v of a lobe from the user's roughness beta_m in (0, 1]: the
// paper's fit, chosen so that beta_m reads alike for M_p and for N_p.
//   v = (0.726 beta_m + 0.812 beta_m^2 + 3.7 beta_m^20)^2
inline double longitudinalVariance(double betaM) {
  return std::pow(0.726 * betaM + 0.812 * betaM * betaM + 3.7 * std::pow(betaM, 20), 2);
}

// The logistic scale s of the azimuthal lobes from beta_n in (0, 1] (the paper's fit):
//   s = sqrt(pi / 8) (0.265 beta_n + 1.194 beta_n^2 + 5.372 beta_n^22)
inline double azimuthalScale(double betaN) {
  return std::sqrt(kPiD / 8) * (0.265 * betaN + 1.194 * betaN * betaN + 5.372 * std::pow(betaN, 22));
}

// d'Eon et al. 2011's longitudinal scattering, energy-conserving for any v:
//   M_p(theta_i, theta_o) = exp(-sin(theta_i) sin(theta_o) / v) I_0(cos(theta_i) cos(theta_o) / v)
//                           / (2 v sinh(1 / v)).
// It is the distribution of the latitude of a direction drawn from a von Mises-Fisher
// distribution of concentration 1/v about the direction of latitude -theta_o (the mirror
// cone of wo): integrating exp((mu . w) / v) over the azimuth about the fibre gives
// 2 pi exp(-b) I_0(a); so integral of M_p cos(theta_i) d(theta_i) over [-pi/2, pi/2] is 1.
// Computed as the exponential of its logarithm, with the normalisation's
//   log(2 v sinh(1/v)) = log(v) + 1/v + log(1 - exp(-2/v))      (longitudinalLogNorm)
// which holds its digits for small v where sinh(1/v) and I_0 overflow.
inline double longitudinalLogNorm(double v) {
  return std::log(v) + 1 / v + std::log1p(-std::exp(-2 / v));
}
inline double longitudinalM(double cosThetaI, double cosThetaO, double sinThetaI, double sinThetaO, double v,
                            double logNorm) {
  double a = cosThetaI * cosThetaO / v, b = sinThetaI * sinThetaO / v;
  return std::exp(logI0(std::abs(a)) - b - logNorm);
}
inline double longitudinalM(double cosThetaI, double cosThetaO, double sinThetaI, double sinThetaO,
                            double v) {
  return longitudinalM(cosThetaI, cosThetaO, sinThetaI, sinThetaO, v, longitudinalLogNorm(v));
}

// The logistic distribution of scale s, centred on 0, its CDF, and its restriction to
// [-pi, pi] (renormalised: the "trimmed" logistic, a density in phi that integrates to 1
// over the circle).
//   logistic(x) = e^(-|x|/s) / (s (1 + e^(-|x|/s))^2),   CDF(x) = 1 / (1 + e^(-x/s))
inline double logistic(double x, double s) {
  double e = std::exp(-std::abs(x) / s);
  return e / (s * (1 + e) * (1 + e));
}
inline double logisticCdf(double x, double s) {
  return 1 / (1 + std::exp(-x / s));
}
// The mass of the logistic on [-pi, pi], the trimmed one's normalisation.
inline double logisticMass(double s) {
  return logisticCdf(kPiD, s) - logisticCdf(-kPiD, s);
}
inline double trimmedLogistic(double x, double s, double mass) {
  return logistic(x, s) / mass;
}
inline double trimmedLogistic(double x, double s) {
  return trimmedLogistic(x, s, logisticMass(s));
}
// Inverts the trimmed CDF: u in [0, 1) to x in [-pi, pi].
inline double sampleTrimmedLogistic(double u, double s) {
  double lo = logisticCdf(-kPiD, s), k = logisticCdf(kPiD, s) - lo;
  double x = -s * std::log(1 / (u * k + lo) - 1);
  return std::clamp(x, -kPiD, kPiD);
}

// The azimuth phi_i - phi_o to which a path of p internal segments takes the ray in a
// smooth cylinder (Marschner et al. 2003):
//   Phi(p) = 2 p gamma_t - 2 gamma_o + p pi.
// p = 0 mirrors wo about the normal at gamma_o from it: -2 gamma_o. Each chord inside
// joins points whose normals are pi - 2 gamma_t apart (an isosceles triangle with the
// centre); the sum of those rotations and of the refractions in and out gives the rest.
// Through the axis (h = 0) TT goes straight on (pi) and TRT comes back (2 pi = 0).
inline double azimuthalDeflection(int p, double gammaO, double gammaT) {
  return 2 * p * gammaT - 2 * gammaO + p * kPiD;
}

// N_p(phi): the trimmed logistic about the deflection, phi - Phi(p) wrapped to [-pi, pi].
inline double azimuthalN(double phi, int p, double s, double gammaO, double gammaT, double mass) {
  double d = std::remainder(phi - azimuthalDeflection(p, gammaO, gammaT), 2 * kPiD);
  return trimmedLogistic(d, s, mass);
}
inline double azimuthalN(double phi, int p, double s, double gammaO, double gammaT) {
  return azimuthalN(phi, p, s, gammaO, gammaT, logisticMass(s));
}

// sigma_a from a reflectance-like colour c (the paper's inversion, fitted to path-traced
// fibres over beta_n): sigma_a = (ln(c) / D(beta_n))^2 per channel, with
//   D(beta_n) = 5.969 - 0.215 beta_n + 2.532 beta_n^2 - 10.73 beta_n^3 + 5.574 beta_n^4
//               + 0.245 beta_n^5.
// colorFromSigmaA is its inverse, c = exp(-D sqrt(sigma_a)): the colour that the paper's
// formula maps to sigma_a (diffuse() and albedo() report it).
inline double colorInversionD(double betaN) {
  double b = betaN;
  return 5.969 - 0.215 * b + 2.532 * b * b - 10.73 * b * b * b + 5.574 * b * b * b * b +
         0.245 * b * b * b * b * b;
}
inline Color sigmaAFromColor(const Color& c, double betaN) {
  double d = colorInversionD(betaN);
  Color s;
  for (int i = 0; i < 3; ++i) {
    // A channel of 0 would absorb infinitely; 1e-4 is already opaque (sigma_a ~ 2.4 per
    // unit radius, e^-9.6 through the middle of the fibre).
    double l = std::log(std::clamp(double(c[i]), 1e-4, 1.0)) / d;
    s[i] = float(l * l);
  }
  return s;
}
inline Color colorFromSigmaA(const Color& sigmaA, double betaN) {
  double d = colorInversionD(betaN);
  Color c;
  for (int i = 0; i < 3; ++i) c[i] = float(std::exp(-d * std::sqrt(std::max(0.0f, sigmaA[i]))));
  return c;
}

// sigma_a of melanin (the paper, after Donner and Jensen's spectra, per unit of
// concentration and per unit radius): eumelanin (brown-black) and pheomelanin (red).
inline Color sigmaAFromMelanin(double eumelanin, double pheomelanin) {
  const double eu[3] = {0.419, 0.697, 1.37}, pheo[3] = {0.187, 0.4, 1.05};
  Color s;
  for (int i = 0; i < 3; ++i) s[i] = float(eumelanin * eu[i] + pheomelanin * pheo[i]);
  return s;
}

// A direction's angles in the fibre frame (see the top).
struct FiberAngles {
  double sinTheta, cosTheta, phi;
};
inline FiberAngles anglesOf(const Vec3f& w) {
  double s = std::clamp(double(w.x), -1.0, 1.0);
  return {s, safeSqrt(1 - s * s), std::atan2(double(w.z), double(w.y))};
}

// The per-material constants: the lobes' variances and logistic scale from the roughness,
// and the cuticle tilt of each lobe.
struct FiberRoughness {
  double v[kPMax + 1];        // longitudinal variance per lobe
  double logNorm[kPMax + 1];  // longitudinalLogNorm(v[p])
  double s;                   // azimuthal logistic scale
  double mass;                // logisticMass(s)
  // The scales of the cuticle tilt the surface by alpha, which shifts each lobe's
  // longitudinal peak: R reflects off the tilted scale and moves by -2 alpha (towards the
  // root), TT by +alpha and TRT by +4 alpha (the paper's Section 4.2, Marschner's
  // shifts). We evaluate M_p(theta_i, theta_o + delta_p): sinDelta, cosDelta for p = 0..2.
  double sinDelta[3], cosDelta[3];

  FiberRoughness(double betaM, double betaN, double alphaRadians) {
    // TT is narrower than R and TRT wider, as the paper (and Marschner's measurements).
    v[0] = longitudinalVariance(betaM);
    v[1] = 0.25 * v[0];
    v[2] = 4 * v[0];
    v[3] = v[2];
    for (int p = 0; p <= kPMax; ++p) logNorm[p] = longitudinalLogNorm(v[p]);
    s = azimuthalScale(betaN);
    mass = logisticMass(s);
    const double delta[3] = {-2 * alphaRadians, alphaRadians, 4 * alphaRadians};
    for (int p = 0; p < 3; ++p) {
      sinDelta[p] = std::sin(delta[p]);
      cosDelta[p] = std::cos(delta[p]);
    }
  }

  // sin and cos of theta_o + delta_p (the angle-sum formulas). |cos|: a tilt that carries
  // theta past a pole (|theta_o + delta| > pi/2) comes back down the other side.
  void tilted(int p, double sinThetaO, double cosThetaO, double& sinP, double& cosP) const {
    if (p >= 3) {
      sinP = sinThetaO;
      cosP = cosThetaO;
      return;
    }
    sinP = sinThetaO * cosDelta[p] + cosThetaO * sinDelta[p];
    cosP = std::abs(cosThetaO * cosDelta[p] - sinThetaO * sinDelta[p]);
  }
};

// The scattering of one fibre at offset h for one outgoing direction wo: everything that
// depends on wo and h but not on wi, computed once per shading point.
class FiberScattering {
 public:
  FiberScattering(const FiberRoughness& r, double eta, const Color& sigmaA, double h, const Vec3f& wo)
      : r_(r) {
    FiberAngles o = anglesOf(wo);
    sinThetaO_ = o.sinTheta;
    cosThetaO_ = o.cosTheta;
    phiO_ = o.phi;
    h = std::clamp(h, -1.0, 1.0);
    gammaO_ = std::asin(h);
    for (int p = 0; p <= kPMax; ++p) r_.tilted(p, sinThetaO_, cosThetaO_, sinOp_[p], cosOp_[p]);

    // Refraction into the fibre (Bravais): the longitudinal angle refracts by Snell's law,
    //   sin(theta_t) = sin(theta_o) / eta,
    // and the projection of the ray into the normal plane refracts as through a 2D
    // interface of the modified index eta' = sqrt(eta^2 - sin^2(theta_o)) / cos(theta_o):
    //   sin(gamma_t) = h / eta' = h cos(theta_o) / sqrt(eta^2 - sin^2(theta_o))
    // (written without the division by cos(theta_o), which is 0 along the fibre).
    double sinThetaT = sinThetaO_ / eta;
    double cosThetaT = safeSqrt(1 - sinThetaT * sinThetaT);
    double sinGammaT = h * cosThetaO_ / std::sqrt(eta * eta - sinThetaO_ * sinThetaO_);
    double cosGammaT = safeSqrt(1 - sinGammaT * sinGammaT);
    gammaT_ = std::asin(std::clamp(sinGammaT, -1.0, 1.0));

    // One internal segment is a chord of the unit circle in the normal plane, of length
    // 2 cos(gamma_t), stretched by 1 / cos(theta_t) along the fibre: its transmittance is
    //   T = exp(-sigma_a 2 cos(gamma_t) / cos(theta_t))     (sigma_a per unit radius).
    // eta > 1 (the material checks it) keeps cos(theta_t) >= sqrt(1 - 1/eta^2) > 0.
    double pathLength = 2 * cosGammaT / cosThetaT;
    // The Fresnel reflectance at the entry point: the angle between wo and the surface
    // normal there has cosine cos(theta_o) cos(gamma_o). The same f holds at each internal
    // reflection and at the exit (the angles inside a cylinder repeat).
    double f = fresnelDielectric(float(cosThetaO_ * std::cos(gammaO_)), float(eta));
    // The attenuation of each lobe, per channel:
    //   A_0 = f,   A_1 = (1 - f)^2 T,   A_2 = A_1 f T = (1 - f)^2 f T^2,
    // and the geometric series of the rest, A_3 = sum_{p >= 3} (1 - f)^2 f^(p-1) T^p
    //   = A_2 f T / (1 - f T).
    // For sigma_a = 0 (T = 1): A_0 + A_1 + A_2 + A_3 = f + (1 - f)^2 / (1 - f) = 1.
    for (int c = 0; c < 3; ++c) {
      double t = std::exp(-double(sigmaA[c]) * pathLength);
      double a1 = (1 - f) * (1 - f) * t, a2 = a1 * f * t, denominator = 1 - f * t;
      a_[0][c] = f;
      a_[1][c] = a1;
      a_[2][c] = a2;
      a_[3][c] = denominator > 0 ? a2 * f * t / denominator : 0;  // f = 1: A_2 = 0 too
    }
    // The lobe probabilities of sample(): each lobe's share of the mean attenuation.
    double total = 0;
    for (int p = 0; p <= kPMax; ++p) {
      lobePdf_[p] = (a_[p][0] + a_[p][1] + a_[p][2]) / 3;
      total += lobePdf_[p];
    }
    for (int p = 0; p <= kPMax; ++p) lobePdf_[p] = total > 0 ? lobePdf_[p] / total : (p == 0 ? 1 : 0);
  }

  // S(wo, wi), per unit solid angle of wi (see the top of the file).
  Color eval(const Vec3f& wi) const {
    FiberAngles i = anglesOf(wi);
    double phi = i.phi - phiO_;
    double sum[3] = {0, 0, 0};
    for (int p = 0; p <= kPMax; ++p) {
      double w = lobe(p, i, phi);
      for (int c = 0; c < 3; ++c) sum[c] += a_[p][c] * w;
    }
    return Color(float(sum[0]), float(sum[1]), float(sum[2]));
  }

  // The density of sample() in solid angle: the same lobes weighted by lobePdf_.
  double pdf(const Vec3f& wi) const {
    FiberAngles i = anglesOf(wi);
    double phi = i.phi - phiO_, sum = 0;
    for (int p = 0; p <= kPMax; ++p) sum += lobePdf_[p] * lobe(p, i, phi);
    return sum;
  }

  // Draws wi: uLobe chooses the lobe p by lobePdf_ and, rescaled to [0, 1), the azimuth;
  // u draws the longitude. False only if no lobe carries energy.
  bool sample(double uLobe, Vec2f u, Vec3f& wi) const {
    int p = 0;
    for (; p < kPMax; ++p) {
      if (uLobe < lobePdf_[p]) break;
      uLobe -= lobePdf_[p];
    }
    if (!(lobePdf_[p] > 0)) return false;
    uLobe = std::clamp(uLobe / lobePdf_[p], 0.0, 1.0 - 1e-12);

    // The longitude: M_p is the latitude of a von Mises-Fisher direction about the mirror
    // cone (see longitudinalM), so draw that direction and keep its latitude. Its angle
    // to the mean direction mu has, with kappa = 1 / v, the CDF
    //   P(cos <= c) = (e^(kappa c) - e^(-kappa)) / (e^kappa - e^(-kappa)),
    // inverted: c = 1 + v log(u + (1 - u) e^(-2/v)); its azimuth psi about mu is uniform.
    // With mu at latitude -theta_o', the latitude of the direction is
    //   sin(theta_i) = -c sin(theta_o') + sqrt(1 - c^2) cos(psi) cos(theta_o').
    double sinO = sinOp_[p], cosO = cosOp_[p];
    double v = r_.v[p], u0 = u.x;
    double x = u0 + (1 - u0) * std::exp(-2 / v);
    // x = 0 only when u0 = 0 and e^(-2/v) underflows: the CDF's end, c = -1 exactly.
    double c = x > 0 ? std::max(-1.0, 1 + v * std::log(x)) : -1.0;
    double sinC = safeSqrt(1 - c * c), cosPsi = std::cos(2 * kPiD * double(u.y));
    double sinThetaI = std::clamp(-c * sinO + sinC * cosPsi * cosO, -1.0, 1.0);
    double cosThetaI = safeSqrt(1 - sinThetaI * sinThetaI);

    // The azimuth: the logistic about the lobe's deflection, uniform for the residual.
    double dphi = p < kPMax ? azimuthalDeflection(p, gammaO_, gammaT_) + sampleTrimmedLogistic(uLobe, r_.s)
                            : 2 * kPiD * uLobe;
    double phiI = phiO_ + dphi;
    wi = Vec3f(float(sinThetaI), float(cosThetaI * std::cos(phiI)), float(cosThetaI * std::sin(phiI)));
    return true;
  }

  const double* attenuation(int p) const { return a_[p]; }
  double lobeProbability(int p) const { return lobePdf_[p]; }
  double gammaO() const { return gammaO_; }
  double gammaT() const { return gammaT_; }

 private:
  // M_p N_p of lobe p for the direction i at relative azimuth phi (no A_p).
  double lobe(int p, const FiberAngles& i, double phi) const {
    double m = longitudinalM(i.cosTheta, cosOp_[p], i.sinTheta, sinOp_[p], r_.v[p], r_.logNorm[p]);
    double n = p < kPMax ? azimuthalN(phi, p, r_.s, gammaO_, gammaT_, r_.mass) : 1 / (2 * kPiD);
    return m * n;
  }

  const FiberRoughness& r_;
  double sinThetaO_, cosThetaO_, phiO_, gammaO_, gammaT_;
  double sinOp_[kPMax + 1], cosOp_[kPMax + 1];  // theta_o tilted for each lobe
  double a_[kPMax + 1][3];
  double lobePdf_[kPMax + 1];
};

}  // namespace lancer::hair
