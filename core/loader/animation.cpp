#include "core/loader/animation.h"

#include <cmath>
#include <optional>

#include "core/error.h"
#include "core/loader/json_path.h"

namespace lancer {

namespace {

// The value between keyframes (f0, a) and (f1, b) at frame f, where a and b have the same
// shape (see animation.h); nullopt otherwise. As (a (f1 - f) + b (f - f0)) / (f1 - f0): exact
// at the keys, and for integers in integer arithmetic, so that keys 0 and 55 over 11 frames
// give 15 at frame 3, not 14.999999999999998.
std::optional<Json> interpolate(const Json& a, const Json& b, int64_t f0, int64_t f1, int64_t f) {
  if (a.is_number() && b.is_number()) {
    const int64_t span = f1 - f0;
    if (a.is_number_integer() && b.is_number_integer()) {
      const __int128 numerator =
          __int128(a.get<int64_t>()) * (f1 - f) + __int128(b.get<int64_t>()) * (f - f0);
      if (numerator % span == 0) return Json(int64_t(numerator / span));
      return Json(double(numerator) / double(span));
    }
    const double x = a.get<double>(), y = b.get<double>();
    return Json((x * double(f1 - f) + y * double(f - f0)) / double(span));
  }
  if (a.is_array() && b.is_array()) {
    if (a.size() != b.size()) return std::nullopt;
    Json out = Json::array();
    for (size_t i = 0; i < a.size(); ++i) {
      std::optional<Json> v = interpolate(a[i], b[i], f0, f1, f);
      if (!v) return std::nullopt;
      out.push_back(std::move(*v));
    }
    return out;
  }
  if (a.is_object() && b.is_object()) {
    if (a.size() != b.size()) return std::nullopt;
    Json out = Json::object();
    for (auto it = a.begin(); it != a.end(); ++it) {
      auto other = b.find(it.key());
      if (other == b.end()) return std::nullopt;
      std::optional<Json> v = interpolate(it.value(), *other, f0, f1, f);
      if (!v) return std::nullopt;
      out[it.key()] = std::move(*v);
    }
    return out;
  }
  return std::nullopt;  // strings, booleans, null, or different kinds
}

// A frame number: a non-negative integer (JSON integers, or doubles with no fraction).
bool readFrame(const Json& value, int& frame) {
  if (!value.is_number()) return false;
  double d = value.get<double>();
  if (!(d >= 0 && d <= 1e9 && d == std::floor(d))) return false;
  frame = int(d);
  return true;
}

std::string keyPath(const std::string& path) {
  return "animation.keys[\"" + path + "\"]";
}

// Checks the animation section's shape; returns it (null without one).
const Json* animationSection(const Json& json, const std::string& name) {
  if (!json.is_object()) return nullptr;
  auto it = json.find("animation");
  if (it == json.end()) return nullptr;
  const Json& a = *it;
  auto fail = [&](const std::string& path, const std::string& message) {
    throw Error(name + ": " + path + ": " + message);
  };
  if (!a.is_object())
    fail("animation", "expected an object with \"keys\" and \"frames\", got " + describeJson(a));
  for (auto k = a.begin(); k != a.end(); ++k)
    if (k.key() != "keys" && k.key() != "frames")
      fail("animation." + k.key(), "unknown key (animation takes \"frames\" and \"keys\")");
  if (auto f = a.find("frames"); f != a.end()) {
    int first = 0, last = 0;
    if (!f->is_array() || f->size() != 2 || !readFrame((*f)[0], first) || !readFrame((*f)[1], last) ||
        first > last)
      fail("animation.frames",
           "expected [first, last], non-negative integers with first <= last, got " + describeJson(*f));
  }
  auto keys = a.find("keys");
  if (keys == a.end()) return &a;
  if (!keys->is_object())
    fail("animation.keys", "expected an object of PATH: [[frame, value], ...], got " + describeJson(*keys));
  for (auto k = keys->begin(); k != keys->end(); ++k) {
    const std::string where = keyPath(k.key());
    if (k.key() == "frame" || k.key().rfind("animation", 0) == 0)
      fail(where, "the frame and the animation cannot be animated");
    const Json& list = k.value();
    if (!list.is_array() || list.empty())
      fail(where, "expected a non-empty list of [frame, value] keyframes, got " + describeJson(list));
    int previous = -1;
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string at = where + "[" + std::to_string(i) + "]";
      if (!list[i].is_array() || list[i].size() != 2)
        fail(at, "expected [frame, value], got " + describeJson(list[i]));
      int frame = 0;
      if (!readFrame(list[i][0], frame))
        fail(at + "[0]", "expected a frame, a non-negative integer, got " + describeJson(list[i][0]));
      if (frame <= previous)
        fail(at + "[0]", "keyframes must be in strictly increasing frame order (" + std::to_string(frame) +
                             " follows " + std::to_string(previous) + ")");
      previous = frame;
    }
  }
  return &a;
}

}  // namespace

void applyAnimation(Json& json, const std::string& name) {
  const Json* section = animationSection(json, name);
  if (!section || !section->contains("keys")) return;
  int frame = 0;
  if (auto f = json.find("frame"); f != json.end() && !readFrame(*f, frame))
    throw Error(name + ": frame: expected a non-negative integer, got " + describeJson(*f));
  const Json keys = (*section)["keys"];  // a copy: setting a path may move the section
  for (auto k = keys.begin(); k != keys.end(); ++k) {
    const Json& list = k.value();
    // The last keyframe at or before the frame (the first one when the frame precedes all).
    size_t at = 0;
    while (at + 1 < list.size() && list[at + 1][0].get<double>() <= frame) ++at;
    Json value = list[at][1];
    int f0 = 0, f1 = 0;
    readFrame(list[at][0], f0);
    if (at + 1 < list.size() && frame > f0 && readFrame(list[at + 1][0], f1)) {
      if (std::optional<Json> v = interpolate(list[at][1], list[at + 1][1], f0, f1, frame))
        value = std::move(*v);
    }
    setJsonPath(json, k.key(), std::move(value), name + ": " + keyPath(k.key()));
  }
}

std::string animationOrigin(const Json& json, const std::string& message) {
  if (!json.is_object() || !json.contains("animation") || !json["animation"].is_object() ||
      !json["animation"].contains("keys") || !json["animation"]["keys"].is_object())
    return "";
  for (auto k = json["animation"]["keys"].begin(); k != json["animation"]["keys"].end(); ++k) {
    const std::string& path = k.key();
    for (const char* after : {":", ".", "["})
      if (message.find(": " + path + after) != std::string::npos) {
        int frame = 0;
        if (json.contains("frame")) readFrame(json["frame"], frame);
        return " (animated: " + keyPath(path) + " at frame " + std::to_string(frame) + ")";
      }
  }
  return "";
}

FrameRange animationFrames(const Json& json, const std::string& name) {
  const Json* section = animationSection(json, name);
  int frame = 0;
  if (json.is_object())
    if (auto f = json.find("frame"); f != json.end()) readFrame(*f, frame);
  if (!section || !section->contains("frames")) return {frame, frame};
  const Json& f = (*section)["frames"];
  return {int(f[0].get<double>()), int(f[1].get<double>())};
}

}  // namespace lancer
