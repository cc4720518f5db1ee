#include "core/error.h"

namespace lancer {

std::string Error::printable(std::string text) {
  for (char& c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return text;
}

std::string quotedToken(std::string_view token) {
  constexpr size_t kMaxShown = 40;
  std::string s = "'";
  for (size_t i = 0; i < token.size() && i < kMaxShown; ++i) {
    unsigned char c = static_cast<unsigned char>(token[i]);
    s += (c >= 0x20 && c < 0x7f) ? char(c) : '?';
  }
  if (token.size() > kMaxShown) s += "...";
  return s + "'";
}

}  // namespace lancer
