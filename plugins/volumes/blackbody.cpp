#include "plugins/volumes/blackbody.h"

#include <array>
#include <cmath>
#include <vector>

namespace lancer {

namespace {

constexpr double kPlanck = 6.62607015e-34, kLightSpeed = 2.99792458e8, kBoltzmann = 1.380649e-23;

// One lobe of the fit: a Gaussian with different widths left and right of its peak.
double lobe(double nm, double peak, double sigmaLeft, double sigmaRight) {
  double t = (nm - peak) / (nm < peak ? sigmaLeft : sigmaRight);
  return std::exp(-0.5 * t * t);
}

// CIE 1931 2-degree colour-matching functions, Wyman, Sloan and Shirley 2013, eq. 2.
Vec3d colourMatching(double nm) {
  double x = 1.056 * lobe(nm, 599.8, 37.9, 31.0) + 0.362 * lobe(nm, 442.0, 16.0, 26.7) -
             0.065 * lobe(nm, 501.1, 20.4, 26.2);
  double y = 0.821 * lobe(nm, 568.8, 46.9, 40.5) + 0.286 * lobe(nm, 530.9, 16.3, 31.1);
  double z = 1.217 * lobe(nm, 437.0, 11.8, 36.0) + 0.681 * lobe(nm, 459.0, 26.0, 13.8);
  return {x, y, z};
}

Color xyzToRec709(const Vec3d& c) {
  return Color(float(3.2404542 * c.x - 1.5371385 * c.y - 0.4985314 * c.z),
               float(-0.9692660 * c.x + 1.8760108 * c.y + 0.0415560 * c.z),
               float(0.0556434 * c.x - 0.2040259 * c.y + 1.0572252 * c.z));
}

constexpr double kTableStep = 5, kTableMax = 20000, kMinimumKelvin = 500, kReferenceKelvin = 1500;

struct BlackbodyTable {
  std::vector<Color> rgb;  // at 0, 5, 10, ... K
  BlackbodyTable() {
    double reference = blackbodyXYZ(kReferenceKelvin).y;
    int n = int(kTableMax / kTableStep) + 1;
    rgb.resize(n);
    for (int i = 0; i < n; ++i) {
      double kelvin = i * kTableStep;
      if (kelvin < kMinimumKelvin) continue;
      // Out-of-gamut reds (below about 1900 K, x > 0.5) give a slightly negative blue:
      // clipped at 0, since emission must not subtract light.
      rgb[i] = max(xyzToRec709(blackbodyXYZ(kelvin) / reference), Color(0.f));
    }
  }
};

}  // namespace

double planckRadiance(double lambda, double kelvin) {
  if (!(kelvin > 0) || !(lambda > 0)) return 0;
  double exponent = kPlanck * kLightSpeed / (lambda * kBoltzmann * kelvin);
  if (exponent > 700) return 0;  // exp would overflow; the radiance is below 1e-290 anyway
  return 2 * kPlanck * kLightSpeed * kLightSpeed / std::pow(lambda, 5) / std::expm1(exponent);
}

Vec3d blackbodyXYZ(double kelvin) {
  Vec3d sum(0, 0, 0);
  for (int nm = 360; nm <= 830; ++nm) sum += colourMatching(nm) * planckRadiance(nm * 1e-9, kelvin) * 1e-9;
  return sum;
}

Color blackbodyRadiance(float kelvin) {
  static const BlackbodyTable table;
  if (!(kelvin >= float(kMinimumKelvin))) return Color(0.f);  // also NaN
  double x = std::min(double(kelvin), kTableMax) / kTableStep;
  size_t i = std::min(size_t(x), table.rgb.size() - 2);
  float f = float(x - double(i));
  return table.rgb[i] * (1 - f) + table.rgb[i + 1] * f;
}

}  // namespace lancer
