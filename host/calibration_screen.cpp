#include "host/calibration_screen.hpp"

#include <algorithm>
#include <cmath>

#include "host/platform.hpp"

namespace furrow::host {

namespace {

constexpr uint32_t paper = 0xfff4f1ea, ink = 0xff20262e, waiting = 0xffc9c4ba, tapped = 0xff7d9a86, fitted = 0xffb0413e;

int32_t median(std::vector<int32_t> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

TargetScreen::TargetScreen(Display& display, hal::PenSource& pen, std::string source_name, int targets)
    : display_(display), pen_(pen), source_name_(std::move(source_name)) {
  screen_.width = display.output_width();
  screen_.height = display.output_height();
  const double dpi = display.dpi(0);
  if (dpi > 0) screen_.width_mm = screen_.width * 25.4 / dpi, screen_.height_mm = screen_.height * 25.4 / dpi;
  const hal::PenDeviceInfo& info = pen.info();
  screen_.area = {info.x.min, info.y.min, info.x.max, info.y.max};
  targets_ = calibration_targets(targets, screen_.width, screen_.height);
  done_.assign(targets_.size(), false);
  frame_.assign(size_t(screen_.width) * size_t(screen_.height), paper);
}

void TargetScreen::fill(int x0, int y0, int x1, int y1, uint32_t colour) {
  x0 = std::max(x0, 0), y0 = std::max(y0, 0);
  x1 = std::min(x1, screen_.width), y1 = std::min(y1, screen_.height);
  for (int y = y0; y < y1; ++y) std::fill_n(frame_.begin() + ptrdiff_t(y) * screen_.width + x0, std::max(0, x1 - x0), colour);
}

// A cross with a gap at its centre, so the point to tap stays visible under the pen's tip.
void TargetScreen::draw_target(const ScreenPoint& p, uint32_t colour, int arm) {
  const int x = int(p.x), y = int(p.y), gap = std::max(2, arm / 6), w = std::max(1, arm / 12);
  fill(x - arm, y - w / 2, x - gap, y - w / 2 + w, colour);
  fill(x + gap + 1, y - w / 2, x + arm + 1, y - w / 2 + w, colour);
  fill(x - w / 2, y - arm, x - w / 2 + w, y - gap, colour);
  fill(x - w / 2, y + gap + 1, x - w / 2 + w, y + arm + 1, colour);
  fill(x, y, x + 1, y + 1, colour);
}

void TargetScreen::draw(int current) {
  std::fill(frame_.begin(), frame_.end(), paper);
  const int arm = std::max(8, std::min(screen_.width, screen_.height) / 30);
  for (size_t i = 0; i < targets_.size(); ++i)
    if (int(i) != current) draw_target(targets_[i], done_[i] ? tapped : waiting, arm * 2 / 3);
  if (current >= 0) draw_target(targets_[size_t(current)], ink, arm);
  show();
}

void TargetScreen::show() {
  display_.upload_all(frame_.data());
  display_.present();
}

bool TargetScreen::next_sample(hal::PenSample& s, std::string& error) {
  while (pending_.empty()) {
    if (quit_requested() || display_.poll_events(true) == DisplayEvent::quit) return error = "calibration stopped", false;
    if (state_ == hal::SourceState::finished) return error = source_name_ + ": the recording ended before every target was tapped", false;
    if (state_ == hal::SourceState::failed) return error = source_name_ + ": " + pen_.error(), false;
    std::vector<hal::PenSample> got;
    state_ = pen_.read(got, monotonic_us());
    pending_.insert(pending_.end(), got.begin(), got.end());
    if (pending_.empty() && state_ != hal::SourceState::finished && state_ != hal::SourceState::failed)
      display_.wait(20, pen_.poll_fd());
  }
  s = pending_.front();
  pending_.pop_front();
  return true;
}

bool TargetScreen::ask(int target, PenTap& tap, std::string& error) {
  draw(target);
  std::vector<int32_t> xs, ys;
  hal::PenSample s;
  while (next_sample(s, error)) {
    if (s.tip_down) {
      xs.push_back(s.x), ys.push_back(s.y);
      continue;
    }
    if (xs.empty()) continue;  // hovering
    tap.target = target;
    tap.x = median(xs), tap.y = median(ys);
    done_[size_t(target)] = true;
    return true;
  }
  return false;
}

void TargetScreen::show_fit(const CalibrationFit& fit, const std::vector<PenTap>& taps) {
  draw(-1);
  for (const PenTap& t : taps) {
    const ScreenPoint p = apply_calibration(fit.matrix, screen_, t.x, t.y);
    fill(int(std::lround(p.x)) - 2, int(std::lround(p.y)) - 2, int(std::lround(p.x)) + 3, int(std::lround(p.y)) + 3, fitted);
  }
  show();
}

}  // namespace furrow::host
