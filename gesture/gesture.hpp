// Gestures: pen samples in, strokes out.
//
// The segmenter watches tip-down/tip-up and proximity and emits stroke begin / point / end
// events with screen positions and normalised pressure. A tablet's frame controls (pad events)
// become the actions an installation binds them to. Later gestures (taps to pick a motif, the
// eraser, turtle polylines from strokes) grow here.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "calib/calib.hpp"
#include "device/fixed/fixed.hpp"
#include "hal/hal.hpp"

namespace furrow::gesture {

enum class StrokeEventType : uint8_t { begin, point, end };

// begin carries the stroke's first point and point each further one (canvas: stroke_begin then
// stroke_to for begin, stroke_to for point). end carries the last point again, with the time of
// the sample that ended the stroke (canvas: stroke_end).
struct StrokeEvent {
  StrokeEventType type;
  furrow::fx x, y;      // pixels
  furrow::fx pressure;  // [0, 1]
  int64_t t_us;
  bool eraser;
};

// The device's whole x/y range, the usual tablet area for calib::PenToScreen.
inline calib::Area full_area(const hal::PenDeviceInfo& info) {
  return calib::Area{info.x.min, info.y.min, info.x.max, info.y.max};
}

// A stroke begins when the tip touches while in proximity and ends when the tip lifts, the pen
// leaves proximity or the tool changes between pen and eraser (the eraser's strokes are flagged).
// A sample whose tool is unknown (none) keeps the current stroke's tool. Pressure is normalised
// from the device's pressure range and clamped to [0, 1]; a device without a pressure range
// (min == max) presses with 1. A point equal to the previous one in position and pressure is
// dropped.
class StrokeSegmenter {
 public:
  StrokeSegmenter(const hal::PenDeviceInfo& info, const calib::PenToScreen& mapping);
  // Calls sink(event) for each event the sample produces (0 to 3 events).
  template <typename Sink>
  void feed(const hal::PenSample& s, Sink&& sink) {
    StrokeEvent ev[3];
    const int n = step(s, ev);
    for (int i = 0; i < n; ++i) sink(ev[i]);
  }
  // Ends an open stroke (the source went away or playback ended).
  template <typename Sink>
  void finish(Sink&& sink) {
    StrokeEvent ev;
    if (close(ev)) sink(ev);
  }
  bool in_stroke() const { return down_; }

 private:
  int step(const hal::PenSample& s, StrokeEvent* out);
  bool close(StrokeEvent& out);
  furrow::fx normalise_pressure(int32_t p) const;
  hal::AxisRange pressure_;
  calib::PenToScreen mapping_;
  bool down_ = false;
  StrokeEvent last_{};
};

// What a frame control does. clear: the visitor's ink goes, the object stays.
enum class PadAction : uint8_t { none, clear };

// Frame controls bound to actions: "CONTROL=ACTION[,CONTROL=ACTION...]" with CONTROL one of
// button:N, key:0xUSAGE (a HID usage, page << 16 | id, for frames that send shortcuts),
// dial:N+ or dial:N- (turned up or down), strip:N (touched); ACTION clear or none. A control acts
// when it is pressed, turned or touched, never when released; unbound controls do nothing.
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
