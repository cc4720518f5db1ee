#include "core/params/params.h"

#include <cmath>

#include "core/error.h"

namespace lancer {

std::string describeJson(const Json& v) {
  std::string text = v.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

Params::Params(const Json& object, std::string file, std::string path)
    : json_(&object),
      file_(std::move(file)),
      path_(std::move(path)),
      read_(std::make_shared<std::set<std::string>>()) {
  if (!object.is_object()) fail("", "expected an object, got " + describeJson(object));
}

bool Params::has(const std::string& key) const {
  return json_->contains(key);
}

std::string Params::pathOf(const std::string& key) const {
  if (key.empty()) return path_.empty() ? "(root)" : path_;
  return path_.empty() ? key : path_ + "." + key;
}

void Params::fail(const std::string& key, const std::string& message) const {
  throw Error(file_ + ": " + pathOf(key) + ": " + message);
}

const Json& Params::value(const std::string& key) const {
  auto it = json_->find(key);
  if (it == json_->end()) fail(key, "missing required key");
  read_->insert(key);
  return *it;
}

double Params::finiteNumber(const std::string& key, const Json& v, const char* expected) const {
  if (!v.is_number()) fail(key, std::string("expected ") + expected + ", got " + describeJson(v));
  double d = v.get<double>();
  if (!std::isfinite(d)) fail(key, std::string("expected ") + expected + ", got " + describeJson(v));
  return d;
}

double Params::number(const std::string& key) const {
  return finiteNumber(key, value(key), "a number");
}
double Params::number(const std::string& key, double fallback) const {
  return has(key) ? number(key) : fallback;
}

double Params::positive(const std::string& key) const {
  double d = finiteNumber(key, value(key), "a positive number");
  if (!(d > 0)) fail(key, "expected a positive number, got " + describeJson(raw(key)));
  return d;
}
double Params::positive(const std::string& key, double fallback) const {
  return has(key) ? positive(key) : fallback;
}

double Params::nonNegative(const std::string& key) const {
  double d = finiteNumber(key, value(key), "a non-negative number");
  if (d < 0) fail(key, "expected a non-negative number, got " + describeJson(raw(key)));
  return d;
}
double Params::nonNegative(const std::string& key, double fallback) const {
  return has(key) ? nonNegative(key) : fallback;
}

int Params::integer(const std::string& key, int fallback, int minimum) const {
  if (!has(key)) return fallback;
  const Json& v = value(key);
  std::string expected = "an integer >= " + std::to_string(minimum);
  if (!v.is_number_integer() && !(v.is_number_float() && std::floor(v.get<double>()) == v.get<double>()))
    fail(key, "expected " + expected + ", got " + describeJson(v));
  double d = v.get<double>();
  if (d < minimum || d > 2147483647.0) fail(key, "expected " + expected + ", got " + describeJson(v));
  return int(d);
}

bool Params::boolean(const std::string& key, bool fallback) const {
  if (!has(key)) return fallback;
  const Json& v = value(key);
  if (!v.is_boolean()) fail(key, "expected true or false, got " + describeJson(v));
  return v.get<bool>();
}

std::string Params::string(const std::string& key) const {
  const Json& v = value(key);
  if (!v.is_string()) fail(key, "expected a string, got " + describeJson(v));
  return v.get<std::string>();
}
std::string Params::string(const std::string& key, const std::string& fallback) const {
  return has(key) ? string(key) : fallback;
}

std::string Params::choice(const std::string& key, std::initializer_list<const char*> choices,
                           const std::string& fallback) const {
  if (!has(key)) return fallback;
  std::string s = string(key);
  std::string list;
  for (const char* c : choices) {
    if (s == c) return s;
    list += (list.empty() ? "" : ", ") + std::string("'") + c + "'";
  }
  fail(key, "expected one of " + list + ", got '" + s + "'");
}

Color Params::color(const std::string& key) const {
  const Json& v = value(key);
  const char* expected = "a non-negative number or a triple of them";
  if (v.is_number()) {
    double d = finiteNumber(key, v, expected);
    if (d < 0) fail(key, std::string("expected ") + expected + ", got " + describeJson(v));
    return Color(float(d));
  }
  if (!v.is_array() || v.size() != 3)
    fail(key, std::string("expected ") + expected + ", got " + describeJson(v));
  Color c;
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>()) || v[i].get<double>() < 0)
      fail(key, std::string("expected ") + expected + ", got " + describeJson(v));
    c[i] = float(v[i].get<double>());
  }
  return c;
}
Color Params::color(const std::string& key, const Color& fallback) const {
  return has(key) ? color(key) : fallback;
}

Vec3d Params::vec3d(const std::string& key) const {
  const Json& v = value(key);
  if (!v.is_array() || v.size() != 3) fail(key, "expected three numbers, got " + describeJson(v));
  Vec3d r;
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
      fail(key, "expected three numbers, got " + describeJson(v));
    r[i] = v[i].get<double>();
  }
  return r;
}
Vec3d Params::vec3d(const std::string& key, const Vec3d& fallback) const {
  return has(key) ? vec3d(key) : fallback;
}

Vec3f Params::vec3(const std::string& key) const {
  return Vec3f(vec3d(key));
}
Vec3f Params::vec3(const std::string& key, const Vec3f& fallback) const {
  return has(key) ? vec3(key) : fallback;
}

std::vector<double> Params::numbers(const std::string& key) const {
  const Json& v = value(key);
  if (!v.is_array()) fail(key, "expected a list of numbers, got " + describeJson(v));
  std::vector<double> out;
  out.reserve(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
      fail(key + "[" + std::to_string(i) + "]", "expected a number, got " + describeJson(v[i]));
    out.push_back(v[i].get<double>());
  }
  return out;
}

Params Params::object(const std::string& key) const {
  const Json& v = value(key);
  if (!v.is_object()) fail(key, "expected an object, got " + describeJson(v));
  return Params(v, file_, pathOf(key));
}

std::vector<Params> Params::objects(const std::string& key) const {
  const Json& v = value(key);
  if (!v.is_array()) fail(key, "expected a list, got " + describeJson(v));
  std::vector<Params> out;
  for (size_t i = 0; i < v.size(); ++i)
    out.emplace_back(v[i], file_, pathOf(key) + "[" + std::to_string(i) + "]");
  return out;
}

const Json& Params::raw(const std::string& key) const {
  return value(key);
}

std::optional<std::string> Params::textureReference(const std::string& key) const {
  auto it = json_->find(key);
  if (it == json_->end() || !it->is_object()) return std::nullopt;
  read_->insert(key);
  Params ref(*it, file_, pathOf(key));
  std::string name = ref.string("texture");
  ref.finish();
  return name;
}

std::vector<std::string> Params::keys() const {
  std::vector<std::string> out;
  for (auto it = json_->begin(); it != json_->end(); ++it) out.push_back(it.key());
  return out;
}

void Params::finish() const {
  for (auto it = json_->begin(); it != json_->end(); ++it)
    if (!read_->count(it.key())) fail(it.key(), "unknown key");
}

}  // namespace lancer
