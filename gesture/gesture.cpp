// Samples to gestures. Integer and fx arithmetic only, like the core.
#include "gesture/gesture.hpp"

namespace furrow::gesture {
namespace {

// Where a tablet does not say its resolution: a common one.
constexpr int32_t assumed_units_per_mm = 100;
// Where it does not say the tilt's: the range spans +-60 degrees, as on most pens.
constexpr int32_t assumed_tilt_half_range_degrees = 60;

fx normalised(int32_t v, const hal::AxisRange& r) {
  if (r.max <= r.min) return fx::from_int(1);
  const int64_t clamped = v < r.min ? r.min : (v > r.max ? r.max : v);
  return fx::ratio(clamped - r.min, int64_t(r.max) - r.min);
}

fx tilt_degrees(int32_t v, const hal::AxisRange& r) {
  if (r.resolution > 0) return fx::ratio(v, r.resolution);
  if (r.max <= r.min) return fx{};
  const int64_t centre2 = int64_t(r.min) + r.max;  // twice the centre
  return fx::ratio((2 * int64_t(v) - centre2) * assumed_tilt_half_range_degrees, int64_t(r.max) - r.min);
}

fx screen_pixels_per_mm(const hal::PenDeviceInfo& info, const calib::PenToScreen& mapping) {
  const int64_t units = int64_t(info.x.max) - info.x.min;
  if (units <= 0) return fx::from_int(1);
  fx x0, y0, x1, y1;
  mapping.map(info.x.min, info.y.min, x0, y0);
  mapping.map(info.x.max, info.y.min, x1, y1);
  const fx span = length(vec3{x1 - x0, y1 - y0, fx{}});
  const int64_t per_mm = info.x.resolution > 0 ? info.x.resolution : assumed_units_per_mm;
  const fx px = fx::ratio(int64_t(span.raw) * per_mm, units * fx::one_raw);
  return px.raw > 0 ? px : fx::from_raw(1);
}

bool same_place(const PenPoint& a, const PenPoint& b) { return a.x == b.x && a.y == b.y && a.pressure == b.pressure; }

}  // namespace

PenGestures::PenGestures(const hal::PenDeviceInfo& info, const calib::PenToScreen& mapping, const GestureFilters& filters,
                         const GestureParams& params)
    : info_(info),
      mapping_(mapping),
      params_(params),
      px_per_mm_(screen_pixels_per_mm(info, mapping)),
      tap_max_px_(params.tap_max_mm * px_per_mm_),
      position_(filters.position, 2, fx::from_int(1) / px_per_mm_),
      pressure_(filters.pressure, 1) {}

PenPoint PenGestures::locate(const hal::PenSample& s) {
  PenPoint p;
  mapping_.map(s.x, s.y, p.x, p.y);
  fx xy[2] = {p.x, p.y};
  position_.filter(xy, s.t_us);
  p.x = xy[0];
  p.y = xy[1];
  p.pressure = normalised(s.pressure, info_.pressure);
  p.tilt_x = tilt_degrees(s.tilt_x, info_.tilt_x);
  p.tilt_y = tilt_degrees(s.tilt_y, info_.tilt_y);
  p.t_us = s.t_us;
  return p;
}

GestureEvent PenGestures::event(GestureType type, const PenPoint& at) const {
  GestureEvent e;
  e.type = type;
  e.at = at;
  e.tool = tool_;
  e.buttons = buttons_;
  return e;
}

fx PenGestures::distance_from_touch(const PenPoint& p) const {
  return length(vec3{p.x - touch_.x, p.y - touch_.y, fx{}});
}

// The stroke ends at its last point, at the time of the sample that ended it; a touch short
// and small enough was a tap.
int PenGestures::lift(int64_t t_us, GestureEvent* out) {
  if (!down_) return 0;
  down_ = false;
  PenPoint end = reported_;
  end.t_us = t_us;
  out[0] = event(GestureType::stroke_end, end);
  if (t_us - touch_.t_us > params_.tap_max_us || wander_ > tap_max_px_) return 1;
  out[1] = event(GestureType::tap, touch_);
  return 2;
}

int PenGestures::buttons_to(uint32_t buttons, GestureEvent* out) {
  int n = 0;
  for (uint8_t i = 0; i < 3; ++i) {
    const uint32_t bit = 1u << i;
    if ((buttons & bit) == (buttons_ & bit)) continue;
    buttons_ ^= bit;
    out[n] = event(buttons & bit ? GestureType::button_down : GestureType::button_up, last_);
    out[n].button = ButtonId{ButtonGroup::stylus, i};
    ++n;
  }
  return n;
}

int PenGestures::leave(int64_t t_us, GestureEvent* out) {
  int n = lift(t_us, out);
  if (!in_range_) return n;
  n += buttons_to(0, out + n);
  PenPoint at = last_;
  at.t_us = t_us;
  out[n++] = event(GestureType::proximity_out, at);
  in_range_ = false;
  position_.reset();
  return n;
}

int PenGestures::step(const hal::PenSample& s, GestureEvent* out) {
  if (!s.in_proximity) return leave(s.t_us, out);
  int n = 0;
  const bool arrived = !in_range_;
  const hal::PenTool tool = s.tool == hal::PenTool::none ? (arrived ? hal::PenTool::pen : tool_) : s.tool;
  // A stroke starts where the tip touched, not where the smoothed hover had got to (that lag
  // would draw a hook into its first millimetre).
  if (s.tip_down && !down_) position_.reset();
  const PenPoint p = locate(s);
  last_ = p;
  if (arrived) {
    in_range_ = true;
    tool_ = tool;
    out[n++] = event(GestureType::proximity_in, p);
  } else if (tool != tool_) {
    n += lift(s.t_us, out + n);
    tool_ = tool;
    out[n++] = event(GestureType::tool_change, p);
  }
  n += buttons_to(s.buttons & 7u, out + n);
  if (!s.tip_down) {
    const bool was_down = down_;
    n += lift(s.t_us, out + n);
    if (arrived || was_down || !same_place(p, reported_)) out[n++] = event(GestureType::hover, p);
    reported_ = p;
    return n;
  }
  PenPoint q = p;
  fx pressure[1] = {q.pressure};
  if (!down_) {
    pressure_.reset();
    pressure_.filter(pressure, s.t_us);
    q.pressure = pressure[0];
    down_ = true;
    long_pressed_ = false;
    touch_ = q;
    wander_ = fx{};
    reported_ = q;
    out[n++] = event(GestureType::stroke_begin, q);
    return n;
  }
  pressure_.filter(pressure, s.t_us);
  q.pressure = pressure[0];
  wander_ = fmax(wander_, distance_from_touch(q));
  if (!same_place(q, reported_)) {
    reported_ = q;
    out[n++] = event(GestureType::stroke_point, q);
  }
  if (!long_pressed_ && wander_ <= tap_max_px_ && s.t_us - touch_.t_us >= params_.long_press_us) {
    long_pressed_ = true;
    out[n++] = event(GestureType::long_press, touch_);
  }
  return n;
}

StrokeSegmenter::StrokeSegmenter(const hal::PenDeviceInfo& info, const calib::PenToScreen& mapping)
    : gestures_(info, mapping, GestureFilters::none()) {}

bool StrokeSegmenter::as_stroke_event(const GestureEvent& e, StrokeEvent& out) {
  switch (e.type) {
    case GestureType::stroke_begin: out.type = StrokeEventType::begin; break;
    case GestureType::stroke_point: out.type = StrokeEventType::point; break;
    case GestureType::stroke_end: out.type = StrokeEventType::end; break;
    default: return false;
  }
  out.x = e.at.x;
  out.y = e.at.y;
  out.pressure = e.at.pressure;
  out.t_us = e.at.t_us;
  out.eraser = e.tool == hal::PenTool::eraser;
  return true;
}

}  // namespace furrow::gesture
