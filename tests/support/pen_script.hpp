// A scripted pen for the kiosk's tests, written the way the demo-recording tool writes a
// recording: hovers, taps (on the tool strip's targets), strokes, the barrel button, frame
// buttons, the pen leaving; on a tablet of ten units a pixel, sampled at 200 Hz.
#pragma once

#include <cmath>
#include <cstdint>

#include "hal/replay/replay.hpp"
#include "host/values.hpp"

namespace furrow_test {

class PenScript {
 public:
  explicit PenScript(furrow::host::Size size = {640, 400}) {
    rec_.info.name = "scripted pen";
    rec_.info.x = {0, size.width * 10 - 1, 10};
    rec_.info.y = {0, size.height * 10 - 1, 10};
    rec_.info.pressure = {0, 1000, 0};
  }
  void hover(double x, double y, int samples = 4) {
    for (int i = 0; i < samples; ++i) add(x, y, 0, false);
  }
  void tap(const furrow::Rect& r) { tap((r.x0 + r.x1) / 2.0, (r.y0 + r.y1) / 2.0); }
  void tap(double x, double y) {
    hover(x, y);
    add(x, y, 600, true);
    add(x, y, 600, true);
    hover(x, y);
  }
  void line(double x0, double y0, double x1, double y1, int steps = 60) {
    hover(x0, y0);
    for (int i = 0; i <= steps; ++i) add(x0 + (x1 - x0) * i / steps, y0 + (y1 - y0) * i / steps, 700, true);
    hover(x1, y1);
  }
  // The tip down at (x, y), one sample.
  void press(double x, double y) { add(x, y, 700, true); }
  void barrel() {
    const furrow::hal::PenSample last = rec_.samples.back();
    add_raw(last, furrow::hal::button_stylus);
    add_raw(last, 0);
  }
  void leave() {
    furrow::hal::PenSample s = rec_.samples.back();
    s.t_us += 5000;
    s.in_proximity = false;
    s.tool = furrow::hal::PenTool::none;
    rec_.samples.push_back(s);
  }
  // The pen away for `us` (out of proximity), then hovering at (x, y) again.
  void away(int64_t us, double x, double y) {
    leave();
    t_ += us;
    hover(x, y);
  }
  // Frame button `number` pressed and released, now.
  void pad_button(uint32_t number) {
    rec_.pad_events.push_back({t_, furrow::hal::PadControl::button, number, 1});
    rec_.pad_events.push_back({t_ + 1000, furrow::hal::PadControl::button, number, 0});
    t_ += 5000;
    hover(last_x_, last_y_);
  }
  const furrow::hal::Recording& recording() const { return rec_; }

 private:
  void add(double x, double y, int32_t pressure, bool tip) {
    last_x_ = x;
    last_y_ = y;
    furrow::hal::PenSample s;
    s.t_us = t_;
    t_ += 5000;
    s.x = int32_t(std::lround(x * 10));
    s.y = int32_t(std::lround(y * 10));
    s.pressure = pressure;
    s.tip_down = tip;
    s.in_proximity = true;
    s.tool = furrow::hal::PenTool::pen;
    rec_.samples.push_back(s);
  }
  void add_raw(furrow::hal::PenSample s, uint32_t buttons) {
    s.t_us = t_;
    t_ += 5000;
    s.buttons = buttons;
    rec_.samples.push_back(s);
  }
  furrow::hal::Recording rec_;
  int64_t t_ = 0;
  double last_x_ = 0, last_y_ = 0;
};

}  // namespace furrow_test
