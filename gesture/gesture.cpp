// Pen-down / pen-up segmentation. Integer and fx arithmetic only, like the core.
#include "gesture/gesture.hpp"

#include <algorithm>
#include <charconv>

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
    const std::string_view binding = text.substr(i, comma - i);
    i = comma + 1;
    if (binding.empty() && text.empty()) break;
    const size_t eq = binding.find('=');
    Binding b{};
    if (eq == std::string_view::npos || !parse_control(binding.substr(0, eq), b.control, b.number, b.direction)) {
      error = binding_error(binding, "expected button:N, key:0xUSAGE, dial:N+, dial:N- or strip:N, then =ACTION");
      return false;
    }
    const std::string_view action = binding.substr(eq + 1);
    if (action == "clear") b.action = PadAction::clear;
    else if (action == "none") b.action = PadAction::none;
    else return error = binding_error(binding, "unknown action (clear or none)"), false;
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
