#include "core/params/json_text.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <unordered_map>
#include <vector>

#include "core/error.h"

namespace lancer {

using Json = nlohmann::ordered_json;

std::string floatRangeProblem(double value) {
  if (std::fabs(value) <= double(FLT_MAX)) return "";
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", value);
  return std::string(text) + " is beyond the range of a float (|x| <= 3.4e38)";
}

namespace {

// Where the parser has read to: the JSON library reads its input through this iterator,
// which counts the lines it passes, so that a check made inside a SAX event can name
// the line of the token just read.
struct ReadPosition {
  size_t line = 1;
};

class CountingIterator {
 public:
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  CountingIterator(const char* p, ReadPosition* position) : p_(p), position_(position) {}
  reference operator*() const { return *p_; }
  CountingIterator& operator++() {
    if (*p_ == '\n') ++position_->line;
    ++p_;
    return *this;
  }
  bool operator==(const CountingIterator& o) const { return p_ == o.p_; }
  bool operator!=(const CountingIterator& o) const { return p_ != o.p_; }

 private:
  const char* p_;
  ReadPosition* position_;
};

// The JSON path of the value being read, for messages: one frame per open container.
struct Frame {
  bool array;
  size_t index = 0;  // arrays: the entries begun so far
  std::string key;   // objects: the current key
  std::unordered_map<std::string, size_t> keyLines;
};

std::string pathOf(const std::vector<Frame>& frames) {
  std::string path;
  for (const Frame& f : frames) {
    if (f.array) {
      if (f.index > 0) path += "[" + std::to_string(f.index - 1) + "]";
    } else if (!f.key.empty() || !f.keyLines.empty()) {
      path += (path.empty() ? "" : ".") + f.key;
    }
  }
  return path.empty() ? "(root)" : path;
}

// A path as deep as the nesting limit would not be one readable line.
std::string shortPath(const std::string& path) {
  constexpr size_t kShown = 40;
  return path.size() <= kShown ? path : path.substr(0, kShown) + "...";
}

// Builds the DOM with the library's own (iterative) builder and checks each event.
class CheckingSax {
 public:
  CheckingSax(Json& result, const std::string& name, const ReadPosition& position, JsonLines lines)
      : dom_(result), name_(name), position_(position), lines_(lines) {}

  bool null() { return value() && dom_.null(); }
  bool boolean(bool b) { return value() && dom_.boolean(b); }
  bool number_integer(Json::number_integer_t n) { return value() && dom_.number_integer(n); }
  bool number_unsigned(Json::number_unsigned_t n) { return value() && dom_.number_unsigned(n); }
  bool number_float(Json::number_float_t d, const Json::string_t& text) {
    value();
    // Overflow beyond a double (1e400) arrives as parse_error; this is the float range.
    std::string problem = floatRangeProblem(d);
    if (!problem.empty()) fail(pathOf(frames_) + ": " + problem);
    return dom_.number_float(d, text);
  }
  bool string(Json::string_t& s) { return value() && dom_.string(s); }
  bool binary(Json::binary_t& b) { return value() && dom_.binary(b); }
  bool start_object(std::size_t n) {
    open(false);
    return dom_.start_object(n);
  }
  bool key(Json::string_t& k) {
    Frame& f = frames_.back();
    f.key = k;
    auto [it, inserted] = f.keyLines.emplace(k, position_.line);
    if (!inserted)
      fail(pathOf(frames_) + ": duplicate key" +
           (lines_ == JsonLines::Named ? " (first on line " + std::to_string(it->second) + ")" : ""));
    return dom_.key(k);
  }
  bool end_object() {
    frames_.pop_back();
    return dom_.end_object();
  }
  bool start_array(std::size_t n) {
    open(true);
    return dom_.start_array(n);
  }
  bool end_array() {
    frames_.pop_back();
    return dom_.end_array();
  }
  template <class Exception>
  bool parse_error(std::size_t, const std::string&, const Exception& e) {
    // The library's message without its own prefix ("[json.exception.parse_error.101]
    // parse error at line 3, column 5: ").
    std::string what = e.what();
    for (const char* start : {"syntax error", "number overflow"}) {
      auto pos = what.find(start);
      if (pos != std::string::npos) {
        what = what.substr(pos);
        break;
      }
    }
    fail("invalid JSON: " + what);
  }

 private:
  // Every value: counts array entries for the path.
  bool value() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
    return true;
  }
  void open(bool array) {
    value();
    if (int(frames_.size()) >= kMaxJsonDepth)
      fail(shortPath(pathOf(frames_)) + ": nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    frames_.push_back(Frame{array});
  }
  [[noreturn]] void fail(const std::string& message) const {
    if (lines_ == JsonLines::Unnamed) throw Error(name_ + ": " + message);
    throw Error(name_ + ":" + std::to_string(position_.line) + ": " + message);
  }

  nlohmann::detail::json_sax_dom_parser<Json> dom_;
  const std::string& name_;
  const ReadPosition& position_;
  JsonLines lines_;
  std::vector<Frame> frames_;
};

}  // namespace

Json parseJsonText(const std::string& text, const std::string& name, JsonLines lines) {
  Json result;
  ReadPosition position;
  CheckingSax sax(result, name, position, lines);
  CountingIterator begin(text.data(), &position), end(text.data() + text.size(), &position);
  Json::sax_parse(begin, end, &sax);
  return result;
}

void checkJsonValues(const Json& json, const std::string& name) {
  auto fail = [&](const std::string& path, const std::string& message) {
    throw Error(name + ": " + (path.empty() ? "(root)" : path) + ": " + message);
  };
  auto checkNumber = [&](const Json& v, const auto& path) {
    if (!v.is_number_float()) return;
    // NaN and Inf are left to the readers, whose messages say what the key expects.
    double d = v.get<double>();
    if (!std::isfinite(d)) return;
    std::string problem = floatRangeProblem(d);
    if (!problem.empty()) fail(path(), problem);
  };
  checkNumber(json, [] { return std::string(); });
  // Depth-first over the containers with an explicit stack; scalars are checked where
  // they stand, so a long list of numbers (an inline mesh) builds no path strings.
  struct Item {
    const Json* value;
    std::string path;
    int depth;
  };
  std::vector<Item> stack;
  if (json.is_structured()) stack.push_back({&json, "", 0});
  while (!stack.empty()) {
    Item item = std::move(stack.back());
    stack.pop_back();
    const Json& v = *item.value;
    if (item.depth >= kMaxJsonDepth)
      fail(shortPath(item.path), "nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    size_t firstChild = stack.size();
    if (v.is_object()) {
      for (auto it = v.begin(); it != v.end(); ++it) {
        auto path = [&] { return item.path.empty() ? it.key() : item.path + "." + it.key(); };
        checkNumber(*it, path);
        if (it->is_structured()) stack.push_back({&*it, path(), item.depth + 1});
      }
    } else {
      for (size_t i = 0; i < v.size(); ++i) {
        auto path = [&] { return item.path + "[" + std::to_string(i) + "]"; };
        checkNumber(v[i], path);
        if (v[i].is_structured()) stack.push_back({&v[i], path(), item.depth + 1});
      }
    }
    std::reverse(stack.begin() + firstChild, stack.end());  // children in file order
  }
}

}  // namespace lancer
