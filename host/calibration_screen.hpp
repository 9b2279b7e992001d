// `furrow calibrate` on the pen display itself: the targets drawn full screen, one asked at a
// time, and the pen's taps on them read straight from the tablet (device units, before any
// mapping, which is what the fit needs). A tap is the pen's tip down and up again; where it
// landed is the median of its samples while down, so a tip that slides as it lifts still counts
// where it was put.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "hal/hal.hpp"
#include "host/calibration.hpp"
#include "host/display/display.hpp"

namespace furrow::host {

class TargetScreen {
 public:
  // `display` has no frame yet: the screen makes one of its whole drawable size. `source_name`
  // names the pen in messages.
  TargetScreen(Display& display, hal::PenSource& pen, std::string source_name, int targets);

  // The screen and tablet the fit is for (the display's millimetres from its density).
  const CalibrationScreen& screen() const { return screen_; }
  // Shows `target` as the one to tap and waits for the pen's tap on it. False with `error` when
  // there will be none: asked to quit, the recording ended, the pen failed.
  bool ask(int target, PenTap& tap, std::string& error);
  // The fit's result: where each tap lands through it, next to its target.
  void show_fit(const CalibrationFit& fit, const std::vector<PenTap>& taps);

 private:
  void draw(int current);
  void draw_target(const ScreenPoint& p, uint32_t colour, int arm);
  void fill(int x0, int y0, int x1, int y1, uint32_t colour);
  void show();
  // The next sample, reading the pen (and waiting) as needed; false with `error` when none comes.
  bool next_sample(hal::PenSample& s, std::string& error);

  Display& display_;
  hal::PenSource& pen_;
  std::string source_name_;
  CalibrationScreen screen_;
  std::vector<ScreenPoint> targets_;
  std::vector<bool> done_;
  std::vector<uint32_t> frame_;
  std::deque<hal::PenSample> pending_;
  hal::SourceState state_ = hal::SourceState::active;
};

}  // namespace furrow::host
