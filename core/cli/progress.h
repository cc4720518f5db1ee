// The command line's progress display: a bar with rate and time left on a terminal,
// nothing until the one-line summary otherwise.
#pragma once
#include <chrono>
#include <cstdint>
#include <string>

namespace lancer {

class ProgressBar {
 public:
  explicit ProgressBar(bool interactive) : interactive_(interactive), start_(std::chrono::steady_clock::now()) {}
  void update(int64_t done, int64_t total, int spp);
  // While a pass runs: its name and units done of total (total 0: not known yet).
  void updatePass(const std::string& name, int64_t done, int64_t total);
  void finish();

 private:
  bool interactive_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
};

std::string formatRate(double perSecond);  // "3.41 M"

}  // namespace lancer
