// Pen-down / pen-up segmentation. Integer and fx arithmetic only, like the core.
#include "gesture/gesture.hpp"

namespace furrow::gesture {

StrokeSegmenter::StrokeSegmenter(const hal::PenDeviceInfo& info, const calib::PenToScreen& mapping)
    : pressure_(info.pressure), mapping_(mapping) {}

fx StrokeSegmenter::normalise_pressure(int32_t p) const {
  if (pressure_.max <= pressure_.min) return fx::from_int(1);
  const int64_t clamped = p < pressure_.min ? pressure_.min : (p > pressure_.max ? pressure_.max : p);
  return fx::ratio(clamped - pressure_.min, int64_t(pressure_.max) - pressure_.min);
}

int StrokeSegmenter::step(const hal::PenSample& s, StrokeEvent* out) {
  int n = 0;
  const bool touching = s.in_proximity && s.tip_down;
  const bool eraser = s.tool == hal::PenTool::none && down_ ? last_.eraser : s.tool == hal::PenTool::eraser;
  if (down_ && (!touching || eraser != last_.eraser)) {
    StrokeEvent end = last_;
    end.type = StrokeEventType::end;
    end.t_us = s.t_us;
    out[n++] = end;
    down_ = false;
  }
  if (!touching) return n;

  StrokeEvent ev{};
  mapping_.map(s.x, s.y, ev.x, ev.y);
  ev.pressure = normalise_pressure(s.pressure);
  ev.t_us = s.t_us;
  ev.eraser = eraser;
  if (!down_) {
    ev.type = StrokeEventType::begin;
    down_ = true;
  } else if (ev.x == last_.x && ev.y == last_.y && ev.pressure == last_.pressure) {
    return n;
  } else {
    ev.type = StrokeEventType::point;
  }
  last_ = ev;
  out[n++] = ev;
  return n;
}

bool StrokeSegmenter::close(StrokeEvent& out) {
  if (!down_) return false;
  out = last_;
  out.type = StrokeEventType::end;
  down_ = false;
  return true;
}

bool draw_event(Canvas& canvas, const StrokeEvent& ev, const PenStyle& style) {
  switch (ev.type) {
    case StrokeEventType::begin: {
      PenStyle pen = style;
      pen.eraser = ev.eraser;
      canvas.stroke_begin(pen);
      canvas.stroke_to(ev.x, ev.y, ev.pressure);
      return true;
    }
    case StrokeEventType::point:
      if (canvas.in_stroke()) canvas.stroke_to(ev.x, ev.y, ev.pressure);
      return false;
    case StrokeEventType::end:
      if (canvas.in_stroke()) canvas.stroke_end();
      return false;
  }
  return false;
}

}  // namespace furrow::gesture
