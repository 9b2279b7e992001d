// The evdev tablet state machine: everything the backend decides about a frame lives here, so
// that the recorded event streams in the tests exercise exactly what a live device does.
#include <algorithm>
#include <cmath>

#include "hal/evdev/evdev.hpp"

namespace furrow::hal::evdev {
namespace {

// BTN_TOOL_PEN .. BTN_TOOL_LENS, as bits of a mask.
constexpr uint32_t tool_bit(unsigned code) { return 1u << (code - BTN_TOOL_PEN); }
constexpr uint32_t pen_tools = tool_bit(BTN_TOOL_PEN) | tool_bit(BTN_TOOL_RUBBER) | tool_bit(BTN_TOOL_BRUSH) |
                               tool_bit(BTN_TOOL_PENCIL) | tool_bit(BTN_TOOL_AIRBRUSH);
constexpr uint32_t puck_tools = tool_bit(BTN_TOOL_MOUSE) | tool_bit(BTN_TOOL_LENS);

bool is_tool_key(unsigned code) { return code >= BTN_TOOL_PEN && code <= BTN_TOOL_LENS && code != BTN_TOOL_FINGER; }

bool is_pen_axis(unsigned code) {
  switch (code) {
    case ABS_X: case ABS_Y: case ABS_Z: case ABS_RZ: case ABS_THROTTLE: case ABS_WHEEL:
    case ABS_PRESSURE: case ABS_DISTANCE: case ABS_TILT_X: case ABS_TILT_Y: case ABS_MISC:
      return true;
    default:
      return false;
  }
}

AxisRange axis(const DeviceDescription& d, unsigned code) {
  AxisRange r;
  if (!d.has_abs(code)) return r;
  const AbsInfo& a = d.absinfo[code];
  r.min = a.minimum;
  r.max = a.maximum;
  r.resolution = a.resolution;
  return r;
}

}  // namespace

bool is_pen_tablet(const DeviceDescription& d) {
  if (!d.has_abs(ABS_X) || !d.has_abs(ABS_Y)) return false;
  if (d.has_key(BTN_TOOL_PEN)) return true;
  return d.has_key(BTN_STYLUS) && d.has_abs(ABS_PRESSURE) && !d.has_abs(ABS_MT_SLOT);
}

PenDeviceInfo pen_device_info(const DeviceDescription& d) {
  PenDeviceInfo info;
  info.name = d.name;
  info.x = axis(d, ABS_X);
  info.y = axis(d, ABS_Y);
  info.pressure = axis(d, ABS_PRESSURE);
  info.pressure.resolution = 0;
  info.tilt_x = axis(d, ABS_TILT_X);
  info.tilt_y = axis(d, ABS_TILT_Y);
  // The kernel gives tilt resolution in units per radian; the sample speaks per degree.
  for (AxisRange* t : {&info.tilt_x, &info.tilt_y})
    t->resolution = int32_t(std::lround(t->resolution * 3.14159265358979323846 / 180.0));
  return info;
}

TabletState::TabletState(const DeviceDescription& d, const TabletQuirks& quirks) : desc_(d), quirks_(quirks) {
  for (unsigned code = BTN_TOOL_PEN; code <= BTN_TOOL_AIRBRUSH; ++code)
    if (d.has_key(code)) has_tool_keys_ = true;
  // The state a device starts in is what its absinfo says the axes hold.
  last_.x = clamp_axis(ABS_X, d.absinfo[ABS_X].value);
  last_.y = clamp_axis(ABS_Y, d.absinfo[ABS_Y].value);
  last_.tilt_x = clamp_axis(ABS_TILT_X, d.absinfo[ABS_TILT_X].value);
  last_.tilt_y = clamp_axis(ABS_TILT_Y, d.absinfo[ABS_TILT_Y].value);
  last_.pressure = 0;
  pending_ = last_;
}

int32_t TabletState::clamp_axis(unsigned code, int32_t v) const {
  if (!desc_.has_abs(code)) return v;
  const AbsInfo& a = desc_.absinfo[code];
  if (a.minimum > a.maximum) return v;
  return std::clamp(v, a.minimum, a.maximum);
}

bool TabletState::feed(const InputEvent& ev, PenSample& out) {
  if (ev.type == EV_SYN) {
    if (ev.code == SYN_DROPPED) {
      dropping_ = true;
      return false;
    }
    if (ev.code != SYN_REPORT) return false;
    if (dropping_) {
      // The frame was cut short by a buffer overrun: nothing in it can be trusted.
      dropping_ = false;
      ++dropped_frames_;
      pending_ = last_;
      pending_tools_ = tools_down_;
      pending_touch_ = touch_;
      pending_buttons_ = buttons_;
      frame_has_pen_ = false;
      return false;
    }
    if (!frame_has_pen_) return false;
    frame_has_pen_ = false;

    const uint32_t tools = pending_tools_;
    tools_down_ = tools;
    touch_ = pending_touch_;
    buttons_ = pending_buttons_;
    const bool puck = (tools & puck_tools) && !(tools & pen_tools);
    if (puck) {
      pending_ = last_;  // a mouse or lens tool on the tablet: no pen state
      return false;
    }
    // A tablet that has tool keys tells proximity with them; a recording that starts with the
    // pen already in proximity shows axes before any tool key, so those count as in proximity.
    const bool in_prox = has_tool_keys_ ? ((tools & pen_tools) != 0 || !seen_tool_event_) : true;
    PenSample s;
    if (!in_prox) {
      // The axes of the frame that ends proximity are the driver's reset values, not a position.
      s = last_;
      s.pressure = 0;
      s.tool = PenTool::none;
      s.buttons = 0;
      s.in_proximity = false;
      s.tip_down = false;
    } else {
      s = pending_;
      s.in_proximity = true;
      s.tool = (tools & tool_bit(BTN_TOOL_RUBBER)) ? PenTool::eraser : PenTool::pen;
      s.tip_down = touch_;
      s.buttons = buttons_;
    }
    last_t_us_ = std::max(last_t_us_, ev.t_us);
    s.t_us = last_t_us_;
    last_ = s;
    pending_ = s;
    out = s;
    return true;
  }
  if (dropping_) return false;
  if (ev.type == EV_ABS) {
    if (!is_pen_axis(ev.code)) return false;
    frame_has_pen_ = true;
    int32_t raw = ev.value;
    if ((ev.code == ABS_TILT_X || ev.code == ABS_TILT_Y) && quirks_.tilt_reported_range) {
      const auto [lo, hi] = *quirks_.tilt_reported_range;
      const AbsInfo& a = desc_.absinfo[ev.code];
      const int64_t span_r = int64_t(hi) - lo, span_d = int64_t(a.maximum) - a.minimum;
      if (span_r > 0 && span_d > 0)
        raw = int32_t(a.minimum + (std::clamp<int64_t>(raw, lo, hi) - lo) * span_d / span_r);
    }
    const int32_t v = clamp_axis(ev.code, raw);
    switch (ev.code) {
      case ABS_X: pending_.x = v; break;
      case ABS_Y: pending_.y = v; break;
      case ABS_PRESSURE: pending_.pressure = v; break;
      case ABS_TILT_X: pending_.tilt_x = v; break;
      case ABS_TILT_Y: pending_.tilt_y = v; break;
      default: break;  // distance, wheel, rotation, tool id: state, but not in a sample
    }
    return false;
  }
  if (ev.type == EV_KEY) {
    if (is_tool_key(ev.code)) {
      seen_tool_event_ = true;
      if (ev.value) pending_tools_ |= tool_bit(ev.code);
      else pending_tools_ &= ~tool_bit(ev.code);
      frame_has_pen_ = true;
      return false;
    }
    uint32_t button = 0;
    switch (ev.code) {
      case BTN_TOUCH:
        pending_touch_ = ev.value != 0;
        frame_has_pen_ = true;
        return false;
      case BTN_STYLUS: button = button_stylus; break;
      case BTN_STYLUS2: button = button_stylus2; break;
      case BTN_STYLUS3: button = button_stylus3; break;
      default: return false;
    }
    if (ev.value) pending_buttons_ |= button;
    else pending_buttons_ &= ~button;
    frame_has_pen_ = true;
  }
  return false;
}

void TabletState::discard_frame() {
  pending_ = last_;
  pending_tools_ = tools_down_;
  pending_touch_ = touch_;
  pending_buttons_ = buttons_;
  frame_has_pen_ = false;
  dropping_ = false;
  ++dropped_frames_;
}

bool TabletState::lost(int64_t t_us, PenSample& out) {
  const bool was_in = last_.in_proximity;
  tools_down_ = pending_tools_ = 0;
  touch_ = pending_touch_ = false;
  buttons_ = pending_buttons_ = 0;
  frame_has_pen_ = false;
  dropping_ = false;
  if (!was_in) return false;
  PenSample s = last_;
  s.pressure = 0;
  s.tool = PenTool::none;
  s.buttons = 0;
  s.in_proximity = false;
  s.tip_down = false;
  last_t_us_ = std::max(last_t_us_, t_us);
  s.t_us = last_t_us_;
  last_ = pending_ = s;
  out = s;
  return true;
}

}  // namespace furrow::hal::evdev
