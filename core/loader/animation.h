// Keyframed animation: the scene's "animation" section evaluated at its "frame", before
// anything is built.
//
//   "frame": 12,
//   "animation": {"frames": [0, 47],
//                 "keys": {"camera.position": [[0, [0, 1, 4]], [47, [2, 1, 3]]],
//                          "objects[1].transform": [[0, [{"rotate": [0, 1, 0, 0]}]],
//                                                   [47, [{"rotate": [0, 1, 0, 90]}]]]}}
//
// Each key of "keys" is a path, the same as --set takes, and maps to keyframes
// [frame, value] in strictly increasing frame order. At frame f the value set at the path is
//   - before the first key: the first key's value; after the last: the last key's value;
//   - between keys (f0, v0) and (f1, v1): v0 + (v1 - v0) s with s = (f - f0) / (f1 - f0),
//     when v0 and v1 have the same shape: numbers, and lists and objects whose leaves are
//     numbers in the same places (a vector, a colour, a transform list of the same steps).
//     Leaves that are integers in both keys stay integers where the value lands on one;
//     elsewhere they are fractions, which an integer key (film.spp) refuses with its path.
//     A transform's rotate [x, y, z, angle] interpolates each of its four numbers: about
//     the same axis, the angle turns at a constant rate;
//   - values of different shapes, and strings and booleans, hold the key at or before f.
// "frames": [first, last] is the scene's default frame range (lancer batch renders it).
//
// The section stays in the scene (the render report shows it); pass caches leave it out of
// their keys, since its effect is already in the values it set.
#pragma once
#include <string>

#include "core/params/params.h"

namespace lancer {

struct FrameRange {
  int first = 0, last = 0;
};

// Sets every animated path of `json` to its value at json["frame"] (default 0). Errors are
// one line, "NAME: animation.keys["PATH"][1][0]: message".
void applyAnimation(Json& json, const std::string& name);

// The frame range of json's "animation.frames" (checked as applyAnimation does), or
// {frame, frame} for a scene without animation.
FrameRange animationFrames(const Json& json, const std::string& name);

// The animated paths of json whose value an error message names ("objects[0].material"),
// as " (animated: animation.keys["objects[0].material"] at frame 3)", or "": a value the
// animation set fails at its target path, and this says where it came from.
std::string animationOrigin(const Json& json, const std::string& message);

}  // namespace lancer
