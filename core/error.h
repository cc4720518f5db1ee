// The one exception type of lancer: its message is the complete one-line error a
// user sees ("scene.json: objects[3].radius: expected a positive number, got -1",
// "bunny.obj:12: face index 40 out of range"). Callers print what() and exit non-zero.
#pragma once
#include <stdexcept>
#include <string>
#include <string_view>

namespace lancer {

// The message is made printable here, for every error at once: scenes, files and the
// parsers' own quotes can put any byte into it (a key or type name with a DEL, a CR in
// a mesh value), and a message must stay one line that cannot drive the terminal.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(printable(message)) {}

  // Control bytes (below 0x20, and DEL) as '?'; UTF-8 stays as it is.
  static std::string printable(std::string text);
};

// An error a file reader found about another scene key than the one naming the file
// (a grid name missing from a .vdb file is the "density_grid" key's error).
class KeyedError : public Error {
 public:
  KeyedError(const std::string& message, std::string keyName) : Error(message), key(std::move(keyName)) {}
  std::string key;
};

// A token of a file as shown in a message: in single quotes, cut short and made
// printable, because a corrupt (or binary) file can hand a reader arbitrarily long runs
// of arbitrary bytes, and a message must stay one readable line.
std::string quotedToken(std::string_view token);

// Raised when a render is stopped on request (SIGINT, KeyboardInterrupt).
class Cancelled : public Error {
 public:
  Cancelled() : Error("render cancelled") {}
};

}  // namespace lancer
