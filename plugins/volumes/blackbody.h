// Blackbody emission for fire: the colour and brightness of a black body at temperature T.
//
// Planck's law gives the spectral radiance of a black body (W sr^-1 m^-3):
//   B(lambda, T) = 2 h c^2 / lambda^5 / (exp(h c / (lambda k T)) - 1).
// Its colour is the CIE 1931 XYZ of that spectrum, X = int B xbar dlambda (Y, Z alike)
// over 360-830 nm, with the colour-matching functions in the multi-lobe Gaussian fit of
// Wyman, Sloan and Shirley (2013), converted to linear Rec.709 (lancer's working space,
// D65 white) by the standard XYZ-to-sRGB matrix.
//
// Scale: lancer's radiance is relative, so blackbodyRadiance(T) is normalised to the black
// body at 1500 K (a candle flame's temperature): its luminance Y is
// Y(T) / Y(1500 K), 1 at 1500 K, about 0.001 at 900 K and 160 at 3000 K. A medium's
// blackbody_scale multiplies it. Below 500 K it is 0 (no visible glow; Y(500 K) is 1e-10
// of Y(1500 K)). Tabulated every 5 K up to 20,000 K and interpolated; above, the last entry.
#pragma once
#include "core/math/vec.h"

namespace lancer {

// Spectral radiance of a black body, W sr^-1 m^-3 (lambda in metres, T in kelvin).
double planckRadiance(double lambdaMetres, double kelvin);
// CIE 1931 XYZ of the black body at T, integrated from 360 to 830 nm in 1 nm steps, in
// W sr^-1 m^-2 per unit of the colour-matching functions (un-normalised).
Vec3d blackbodyXYZ(double kelvin);
// Linear Rec.709 radiance, relative to the black body at 1500 K (luminance 1 there).
Color blackbodyRadiance(float kelvin);

}  // namespace lancer
