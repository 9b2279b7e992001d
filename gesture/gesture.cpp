// Samples to gestures. Integer and fx arithmetic only, like the core.
#include "gesture/gesture.hpp"

#include <algorithm>
#include <charconv>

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

// The stroke ends at its last point, at the time given.
bool PenGestures::cut_stroke(int64_t t_us, GestureEvent& out) {
  if (!down_) return false;
  down_ = false;
  PenPoint end = reported_;
  end.t_us = t_us;
  out = event(GestureType::stroke_end, end);
  return true;
}

// The stroke ends at the time of the sample that ended it; a touch short and small enough was
// a tap.
int PenGestures::lift(int64_t t_us, GestureEvent* out) {
  if (!cut_stroke(t_us, out[0])) return 0;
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

namespace {

bool whole_number(std::string_view s, uint32_t& out, int base) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out, base);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// "button:3", "key:0x07001d", "dial:1+", "strip:2".
bool parse_control(std::string_view c, hal::PadControl& control, uint32_t& number, int& direction) {
  const size_t colon = c.find(':');
  if (colon == std::string_view::npos) return false;
  const std::string_view kind = c.substr(0, colon);
  std::string_view n = c.substr(colon + 1);
  direction = 0;
  if (kind == "button") control = hal::PadControl::button;
  else if (kind == "strip") control = hal::PadControl::strip;
  else if (kind == "dial") control = hal::PadControl::dial;
  else if (kind == "key") control = hal::PadControl::key;
  else return false;
  if (control == hal::PadControl::key)
    return n.substr(0, 2) == "0x" && whole_number(n.substr(2), number, 16) && number > 0;
  if (control == hal::PadControl::dial) {
    if (n.empty() || (n.back() != '+' && n.back() != '-')) return false;
    direction = n.back() == '+' ? 1 : -1;
    n.remove_suffix(1);
  }
  return whole_number(n, number, 10) && number >= 1 && number <= 255;
}

// "'BINDING': problem", built by appending (g++ 12 warns falsely on "'" + std::string(...)).
std::string binding_error(std::string_view binding, std::string_view problem) {
  std::string e = "'";
  e.append(binding).append("': ").append(problem);
  return e;
}

}  // namespace

bool PadActions::parse(std::string_view text, PadActions& out, std::string& error) {
  PadActions parsed;
  size_t i = 0;
  while (i <= text.size()) {
    const size_t comma = std::min(text.find(',', i), text.size());
    std::string_view binding = text.substr(i, comma - i);
    i = comma + 1;
    // Blanks around a binding are a list's spacing (a settings file's "a=x, b=y").
    while (!binding.empty() && (binding.front() == ' ' || binding.front() == '\t')) binding.remove_prefix(1);
    while (!binding.empty() && (binding.back() == ' ' || binding.back() == '\t')) binding.remove_suffix(1);
    if (binding.empty() && text.empty()) break;
    const size_t eq = binding.find('=');
    Binding b{};
    if (eq == std::string_view::npos || !parse_control(binding.substr(0, eq), b.control, b.number, b.direction)) {
      error = binding_error(binding, "expected button:N, key:0xUSAGE, dial:N+, dial:N- or strip:N, then =ACTION");
      return false;
    }
    const std::string_view action = binding.substr(eq + 1);
    if (action == "clear") b.action = PadAction::clear;
    else if (action == "undo") b.action = PadAction::undo;
    else if (action == "redo") b.action = PadAction::redo;
    else if (action == "none") b.action = PadAction::none;
    else return error = binding_error(binding, "unknown action (clear, undo, redo or none)"), false;
    parsed.bindings_.push_back(b);
  }
  out = std::move(parsed);
  return true;
}

PadAction PadActions::action_for(const hal::PadEvent& e) const {
  if (e.value == 0) return PadAction::none;  // a release, a strip let go, a dial at rest
  const int direction = e.control == hal::PadControl::dial ? (e.value > 0 ? 1 : -1) : 0;
  for (const Binding& b : bindings_)
    if (b.control == e.control && b.number == e.number && b.direction == direction) return b.action;
  return PadAction::none;
}

}  // namespace furrow::gesture
