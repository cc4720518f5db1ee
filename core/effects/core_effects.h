// The effects that the core's own rendering functions test: integrators, shading,
// visibility and shadow rays read these ids. Any part may declare further effects by
// name (core/effects/effects.h); these are only the ones the core itself consumes.
#pragma once
#include "core/effects/effects.h"

namespace lancer::effects {

inline const EffectId kReflection = effectId("reflection");
inline const EffectId kRefraction = effectId("refraction");
inline const EffectId kTransparency = effectId("transparency");
inline const EffectId kTransparentShadows = effectId("transparent_shadows");
inline const EffectId kAmbient = effectId("ambient");
inline const EffectId kEmission = effectId("emission");
inline const EffectId kBump = effectId("bump_mapping");
inline const EffectId kAlphaCutouts = effectId("alpha_cutouts");
inline const EffectId kRayDifferentials = effectId("ray_differentials");
inline const EffectId kMedia = effectId("media");

}  // namespace lancer::effects
