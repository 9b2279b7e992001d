#include "host/progress_bar.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace furrow::host {

ProgressBar::ProgressBar(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled && isatty(STDERR_FILENO)) {}

void ProgressBar::update(double fraction, const char* stage) {
  if (!enabled_) return;
  struct Share {
    const char* stage;
    double start, width;
  };
  static constexpr Share shares[] = {
      {"normals", 0.00, 0.30}, {"fitting", 0.30, 0.40}, {"sampling", 0.70, 0.22}, {"distance", 0.92, 0.08}};
  double overall = fraction;
  for (const Share& s : shares)
    if (std::string(stage) == s.stage) overall = s.start + s.width * std::clamp(fraction, 0.0, 1.0);
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  const int percent = std::clamp(int(overall * 100), 0, 100);
  constexpr int width = 30;
  const int filled = std::clamp(int(overall * width + 0.5), 0, width);
  std::fprintf(stderr, "\r%s [%s%s] %3d%% %-8s", label_.c_str(), std::string(size_t(filled), '#').c_str(),
               std::string(size_t(width - filled), ' ').c_str(), percent, stage);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::finish() {
  if (enabled_ && drawn_) {
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
  }
  drawn_ = false;
}

}  // namespace furrow::host
