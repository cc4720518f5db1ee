#include "core/loader/json_path.h"

#include "core/error.h"

namespace lancer {

void setJsonPath(Json& json, const std::string& key, Json value, const std::string& where) {
  Json* node = &json;
  size_t i = 0;
  while (i < key.size()) {
    if (key[i] == '.') ++i;
    if (i < key.size() && key[i] == '[') {
      size_t close = key.find(']', i);
      if (close == std::string::npos) throw Error(where + ": unclosed '['");
      std::string digits = key.substr(i + 1, close - i - 1);
      if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos)
        throw Error(where + ": expected a list index, got '[" + digits + "]'");
      size_t index = std::stoul(digits);
      if (!node->is_array() || index >= node->size())
        throw Error(where + ": " + key.substr(0, close + 1) + " is not an existing list entry");
      node = &(*node)[index];
      i = close + 1;
    } else {
      size_t end = key.find_first_of(".[", i);
      std::string part = key.substr(i, end == std::string::npos ? std::string::npos : end - i);
      if (part.empty()) throw Error(where + ": empty key name in '" + key + "'");
      if (node->is_null()) *node = Json::object();  // a key the scene does not have yet
      if (!node->is_object()) throw Error(where + ": " + key.substr(0, i - 1) + " is not an object");
      node = &(*node)[part];
      i = end == std::string::npos ? key.size() : end;
    }
  }
  *node = std::move(value);
}

}  // namespace lancer
