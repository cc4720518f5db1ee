#include "core/cli/progress.h"

#include <cstdio>

namespace lancer {

std::string formatRate(double v) {
  char buf[32];
  if (v >= 1e9) std::snprintf(buf, sizeof buf, "%.2f G", v / 1e9);
  else if (v >= 1e6) std::snprintf(buf, sizeof buf, "%.2f M", v / 1e6);
  else if (v >= 1e3) std::snprintf(buf, sizeof buf, "%.2f k", v / 1e3);
  else std::snprintf(buf, sizeof buf, "%.0f ", v);
  return buf;
}

void ProgressBar::update(int64_t done, int64_t total, int spp) {
  if (!interactive_ || total <= 0) return;
  double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  double fraction = double(done) / double(total);
  constexpr int kWidth = 30;
  int filled = int(fraction * kWidth);
  std::string bar(filled, '#');
  bar.resize(kWidth, '-');
  double rate = elapsed > 0 ? double(done) * spp / elapsed : 0;
  double left = fraction > 0 ? elapsed * (1 - fraction) / fraction : 0;
  std::fprintf(stderr, "\r[%s] %3d%%  %ssamples/s  %.1f s left ", bar.c_str(), int(fraction * 100),
               formatRate(rate).c_str(), left);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::updatePass(const std::string& name, int64_t done, int64_t total) {
  if (!interactive_) return;
  if (total > 0)
    std::fprintf(stderr, "\rpass %s: %3d%% (%lld/%lld)      ", name.c_str(),
                 int(100.0 * double(done) / double(total)), static_cast<long long>(done),
                 static_cast<long long>(total));
  else
    std::fprintf(stderr, "\rpass %s ...      ", name.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::finish() {
  if (drawn_) std::fprintf(stderr, "\r%80s\r", "");
}

}  // namespace lancer
