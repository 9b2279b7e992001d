// A one-line progress bar on stderr for long jobs (fitting a scan), redrawn at most ten times a
// second; nothing when stderr is not a terminal (logs and pipes get only the final summary).
#pragma once

#include <chrono>
#include <string>

namespace furrow::host {

class ProgressBar {
 public:
  ProgressBar(std::string label, bool enabled);
  ~ProgressBar() { finish(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // `fraction` of `stage` done; the scan pipeline's stages (normals, fitting, sampling,
  // distance) each have their share of the whole bar.
  void update(double fraction, const char* stage);
  // Clears the bar's line.
  void finish();

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_draw_{};
};

}  // namespace furrow::host
