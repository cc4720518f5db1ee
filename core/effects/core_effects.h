// The effects that the core's own rendering functions test: integrators, shading,
// visibility and shadow rays read these ids. Any part may declare further effects by
// name (core/effects/effects.h); these are only the ones the core itself consumes.
#pragma once
#include "core/effects/effects.h"

namespace lancer::effects {

// Fixed ids: effects.cpp interns these names first, in this order (kCoreNames), so that
// scene.effects.runs(kReflection) is a bit test at a constant position, as cheap as a
// bool field (the hot loops test them per ray).
constexpr EffectId kReflection{0};
constexpr EffectId kRefraction{1};
constexpr EffectId kTransparency{2};
constexpr EffectId kTransparentShadows{3};
constexpr EffectId kAmbient{4};
constexpr EffectId kEmission{5};
constexpr EffectId kBump{6};
constexpr EffectId kAlphaCutouts{7};
constexpr EffectId kRayDifferentials{8};
constexpr EffectId kMedia{9};
constexpr EffectId kTextures{10};
inline constexpr const char* kCoreNames[] = {"reflection",   "refraction", "transparency",  "transparent_shadows",
                                             "ambient",      "emission",   "bump_mapping",  "alpha_cutouts",
                                             "ray_differentials", "media", "textures"};

}  // namespace lancer::effects
