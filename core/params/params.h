// Params: the typed dictionary that every scene object is built from.
//
// It wraps one JSON object together with the file and JSON path it came from, so
// that every error names both ("whitted.json: objects[2].radius: expected a positive
// number, got -1"). Each getter marks its key as read; finish() then rejects any key
// nobody read, so a typo in a scene is an error and never silently ignored.
#pragma once
#include <initializer_list>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/math/vec.h"

namespace lancer {

using Json = nlohmann::ordered_json;

class Params {
 public:
  Params(const Json& object, std::string file, std::string path);

  bool has(const std::string& key) const;
  // The JSON path of a key of this object ("objects[2].radius").
  std::string pathOf(const std::string& key) const;
  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }
  // The whole object as given (cache keys of passes hash it).
  const Json& json() const { return *json_; }
  // Throws Error("FILE: PATH.KEY: message"); key may be empty for the object itself.
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  // Numbers. Without a default the key is required. NaN and Inf are always rejected.
  double number(const std::string& key) const;
  double number(const std::string& key, double fallback) const;
  double positive(const std::string& key) const;
  double positive(const std::string& key, double fallback) const;
  double nonNegative(const std::string& key, double fallback) const;
  double nonNegative(const std::string& key) const;
  int integer(const std::string& key, int fallback, int minimum) const;

  bool boolean(const std::string& key, bool fallback) const;
  std::string string(const std::string& key) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  // A string that must be one of `choices`.
  std::string choice(const std::string& key, std::initializer_list<const char*> choices,
                     const std::string& fallback) const;

  // A colour: one non-negative number (grey) or a triple of them.
  Color color(const std::string& key, const Color& fallback) const;
  Color color(const std::string& key) const;
  // Any three finite numbers.
  Vec3f vec3(const std::string& key) const;
  Vec3f vec3(const std::string& key, const Vec3f& fallback) const;
  // The same in double, for positions that must keep their digits far from the origin.
  Vec3d vec3d(const std::string& key) const;
  Vec3d vec3d(const std::string& key, const Vec3d& fallback) const;
  std::vector<double> numbers(const std::string& key) const;  // a list of finite numbers

  // Nested objects and lists of objects; their own unread keys are checked by their finish().
  Params object(const std::string& key) const;
  std::vector<Params> objects(const std::string& key) const;
  // The raw JSON of a key (marks it read). For values whose form varies (textures, transforms).
  const Json& raw(const std::string& key) const;
  // The name of a texture when the key holds {"texture": NAME}, otherwise nothing.
  std::optional<std::string> textureReference(const std::string& key) const;

  // The keys of this object, in file order.
  std::vector<std::string> keys() const;
  // Errors for the first key nobody read.
  void finish() const;
  // Marks a key as read without reading it (keys that an earlier stage consumed, like "type").
  void ignore(const std::string& key) const { read_->insert(key); }

 private:
  const Json& value(const std::string& key) const;
  double finiteNumber(const std::string& key, const Json& v, const char* expected) const;

  const Json* json_;
  std::string file_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> read_;
};

// "a number" / "a string" ... for messages: the JSON type of a value and its text.
std::string describeJson(const Json& value);

}  // namespace lancer
