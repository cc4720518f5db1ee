// The one exception type of lancer: its message is the complete one-line error a
// user sees ("scene.json: objects[3].radius: expected a positive number, got -1",
// "bunny.obj:12: face index 40 out of range"). Callers print what() and exit non-zero.
#pragma once
#include <stdexcept>
#include <string>

namespace lancer {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Raised when a render is stopped on request (SIGINT, KeyboardInterrupt).
class Cancelled : public Error {
 public:
  Cancelled() : Error("render cancelled") {}
};

}  // namespace lancer
