// Gestures: pen samples in, what the pen did out.
//
// PenGestures maps each sample to the screen (calib), smooths position and pressure with the
// 1€ filter (Casiez, Roussel, Vogel, CHI 2012) and tells what happened: the pen came into
// range, hovered, touched and drew (stroke begin / point / end), tapped (a short, small touch),
// held still (long press), pressed or released a barrel button, turned to the eraser end, left
// range. Thresholds are millimetres on the tablet (its resolution), time is the samples' own
// timestamps, and everything is integer and fx arithmetic, so a recording gives the same events
// however fast it is replayed and on every machine.
//
// StrokeSegmenter is the strokes alone, unfiltered: begin / point / end, for callers that only
// cut a recording into strokes.
//
// PadActions binds a tablet's frame controls (pad events) to the actions an installation chooses.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "calib/calib.hpp"
#include "device/fixed/fixed.hpp"
#include "hal/hal.hpp"

namespace furrow::gesture {

// The device's whole x/y range, the usual tablet area for calib::PenToScreen.
inline calib::Area full_area(const hal::PenDeviceInfo& info) {
  return calib::Area{info.x.min, info.y.min, info.x.max, info.y.max};
}

// ------------------------------------------------------------------------------ the 1€ filter

// A 1€ filter's parameters in fixed point. The cutoff is min_cutoff + beta * speed, speed in
// the units the filter is given per second (mm/s for the position, pressure range/s).
struct OneEuroParams {
  bool on = false;
  fx min_cutoff;  // Hz
  fx beta;        // Hz per unit/s
  fx d_cutoff;    // Hz, of the speed estimate
  // Exact: the setting's millionths to the nearest fx.
  static OneEuroParams from(const hal::OneEuroSetting& s);
};

// The defaults where neither the tablets file nor the settings choose, measured on the real
// recordings (bench_gesture, docs/PERFORMANCE.md).
OneEuroParams default_position_filter();
OneEuroParams default_pressure_filter();

// A first-order low-pass's smoothing factor at `cutoff` Hz over dt_us: 1 / (1 + 1 / (2 pi fc dt)).
fx smoothing_factor(fx cutoff_hz, int64_t dt_us);

// The filter over one or two channels sharing one speed (the position's x and y). Samples come
// with their timestamps; a first sample, or one after a pause of more than max_gap_us, passes
// through and restarts the filter.
class OneEuroFilter {
 public:
  static constexpr int64_t max_gap_us = 500000;
  OneEuroFilter() = default;
  // `rate_scale`: channel units to the units beta is given in (pixels to millimetres).
  OneEuroFilter(const OneEuroParams& params, int channels, fx rate_scale = fx::from_int(1));
  void reset() { primed_ = false; }
  // Filters v[0 .. channels) in place.
  void filter(fx* v, int64_t t_us);
  bool on() const { return params_.on; }

 private:
  OneEuroParams params_{};
  int channels_ = 1;
  fx rate_scale_ = fx::from_int(1);
  bool primed_ = false;
  int64_t t_us_ = 0, dt_us_ = 5000;
  fx value_[2]{}, rate_[2]{};
};

// Position and pressure filters resolved: the source's (tablets file), the settings over them,
// the defaults for what neither gives.
struct GestureFilters {
  OneEuroParams position = default_position_filter();
  OneEuroParams pressure = default_pressure_filter();
  static GestureFilters resolve(const hal::PenFilters& chosen);
  static GestureFilters none() { return {OneEuroParams{}, OneEuroParams{}}; }
};

// ------------------------------------------------------------------------------- gestures

enum class GestureType : uint8_t {
  proximity_in,   // the pen came into range (tool: which end)
  hover,          // in range, tip up, moved (or first seen)
  stroke_begin,   // the tip touched: the stroke's first point, to be drawn at once
  stroke_point,   // a further point (one equal to the last in position and pressure is dropped)
  stroke_end,     // the tip lifted, the pen left range or turned, or the stroke was cut: the
                  // last point again, at the time of the sample (or cut) that ended it
  tap,            // after a stroke_end whose touch was short and small: at the touch's first point
  long_press,     // the tip held still: once per touch, while it is down, at its first point
  button_down,    // `button` was pressed
  button_up,      // `button` was released
  tool_change,    // the pen turned to the other end while in range (`tool` is the new one)
  proximity_out,  // the pen left range: its last point
};

// Which button: the pen's barrel buttons today. A tablet's own buttons (pad, frame) are another
// group with their own indices, carried by the same events.
enum class ButtonGroup : uint8_t { stylus, pad };
struct ButtonId {
  ButtonGroup group = ButtonGroup::stylus;
  uint8_t index = 0;  // stylus: 0 the lower barrel button (hal::button_stylus), 1 the upper, 2 a third
  friend bool operator==(const ButtonId&, const ButtonId&) = default;
};

// Where the pen is, filtered, on the screen.
struct PenPoint {
  fx x, y;            // pixels
  fx pressure;        // [0, 1]
  fx tilt_x, tilt_y;  // degrees towards +x and +y
  int64_t t_us = 0;   // the sample's time
};

struct GestureEvent {
  GestureType type;
  PenPoint at;
  hal::PenTool tool = hal::PenTool::pen;  // pen or eraser
  ButtonId button{};                      // button events
  uint32_t buttons = 0;                   // stylus buttons held (hal::button_* bits)
};

// Thresholds of the gestures, in millimetres on the tablet and microseconds of sample time.
struct GestureParams {
  int64_t tap_max_us = 300000;       // a tap lifts within this
  fx tap_max_mm = fx::ratio(3, 2);   // and stays this close to where it touched
  int64_t long_press_us = 700000;    // held this long, as close: a long press
};

class PenGestures {
 public:
  static constexpr int max_events_per_sample = 12;
  PenGestures(const hal::PenDeviceInfo& info, const calib::PenToScreen& mapping,
              const GestureFilters& filters = {}, const GestureParams& params = {});
  // Calls sink(const GestureEvent&) for each event the sample produces.
  template <typename Sink>
  void feed(const hal::PenSample& s, Sink&& sink) {
    GestureEvent ev[max_events_per_sample];
    const int n = step(s, ev);
    for (int i = 0; i < n; ++i) sink(ev[i]);
  }
  // The source went away or playback ended: ends a stroke and the proximity, if open.
  template <typename Sink>
  void finish(Sink&& sink) {
    GestureEvent ev[max_events_per_sample];
    const int n = leave(last_.t_us, ev);
    for (int i = 0; i < n; ++i) sink(ev[i]);
  }

  // The stroke in progress, if any, ends at t_us (the ink it drew is being cleared): a stroke_end
  // and no tap; a tip still down begins a new stroke at its next sample.
  template <typename Sink>
  void cut(int64_t t_us, Sink&& sink) {
    GestureEvent ev;
    if (cut_stroke(t_us, ev)) sink(ev);
  }

  bool in_proximity() const { return in_range_; }
  bool in_stroke() const { return down_; }
  hal::PenTool tool() const { return tool_; }
  const PenPoint& last() const { return last_; }
  // Screen pixels per millimetre of tablet (from the x resolution; 100 units/mm if unknown).
  fx pixels_per_mm() const { return px_per_mm_; }

 private:
  int step(const hal::PenSample& s, GestureEvent* out);
  int leave(int64_t t_us, GestureEvent* out);
  int lift(int64_t t_us, GestureEvent* out);
  bool cut_stroke(int64_t t_us, GestureEvent& out);
  int buttons_to(uint32_t buttons, GestureEvent* out);
  PenPoint locate(const hal::PenSample& s);
  GestureEvent event(GestureType type, const PenPoint& at) const;
  fx distance_from_touch(const PenPoint& p) const;

  hal::PenDeviceInfo info_;
  calib::PenToScreen mapping_;
  GestureParams params_;
  fx px_per_mm_ = fx::from_int(1);
  fx tap_max_px_{};
  OneEuroFilter position_, pressure_;
  bool in_range_ = false, down_ = false, long_pressed_ = false;
  hal::PenTool tool_ = hal::PenTool::pen;
  uint32_t buttons_ = 0;
  PenPoint last_{};      // the last point seen
  PenPoint touch_{};     // where and when the tip touched
  PenPoint reported_{};  // the last point a hover or stroke event carried
  fx wander_{};          // farthest the touch went from its first point
};

// ------------------------------------------------------------------- strokes alone (unfiltered)

enum class StrokeEventType : uint8_t { begin, point, end };

// begin carries the stroke's first point and point each further one. end carries the last point
// again, with the time of the sample that ended the stroke.
struct StrokeEvent {
  StrokeEventType type;
  furrow::fx x, y;      // pixels
  furrow::fx pressure;  // [0, 1]
  int64_t t_us;
  bool eraser;
};

// PenGestures' strokes without filtering: a stroke begins when the tip touches while in
// proximity and ends when the tip lifts, the pen leaves proximity or the tool changes between
// pen and eraser (the eraser's strokes are flagged). A sample whose tool is unknown (none) keeps
// the current tool. Pressure is normalised from the device's pressure range and clamped to
// [0, 1]; a device without a pressure range (min == max) presses with 1. A point equal to the
// previous one in position and pressure is dropped.
class StrokeSegmenter {
 public:
  StrokeSegmenter(const hal::PenDeviceInfo& info, const calib::PenToScreen& mapping);
  template <typename Sink>
  void feed(const hal::PenSample& s, Sink&& sink) {
    gestures_.feed(s, [&](const GestureEvent& e) { forward(e, sink); });
  }
  // Ends an open stroke (the source went away or playback ended).
  template <typename Sink>
  void finish(Sink&& sink) {
    gestures_.finish([&](const GestureEvent& e) { forward(e, sink); });
  }
  bool in_stroke() const { return gestures_.in_stroke(); }

 private:
  template <typename Sink>
  static void forward(const GestureEvent& e, Sink& sink) {
    StrokeEvent s;
    if (!as_stroke_event(e, s)) return;
    sink(s);
  }
  static bool as_stroke_event(const GestureEvent& e, StrokeEvent& out);
  PenGestures gestures_;
};

// What a frame control does. clear: the visitor's ink goes, the object stays; undo and redo:
// as the tool strip's (a kiosk without the strip does nothing for them).
enum class PadAction : uint8_t { none, clear, undo, redo };

// Frame controls bound to actions: "CONTROL=ACTION[,CONTROL=ACTION...]" with CONTROL one of
// button:N, key:0xUSAGE (a HID usage, page << 16 | id, for frames that send shortcuts),
// dial:N+ or dial:N- (turned up or down), strip:N (touched); ACTION clear, undo, redo or none.
// A control acts when it is pressed, turned or touched, never when released; unbound controls
// do nothing.
class PadActions {
 public:
  // False with `error` naming the binding and the problem.
  static bool parse(std::string_view text, PadActions& out, std::string& error);
  PadAction action_for(const hal::PadEvent& e) const;
  bool empty() const { return bindings_.empty(); }

 private:
  struct Binding {
    hal::PadControl control;
    uint32_t number;
    int direction;  // dials: +1 up, -1 down; 0 otherwise
    PadAction action;
  };
  std::vector<Binding> bindings_;
};

}  // namespace furrow::gesture
