// The stroke pipeline: pen samples from a source are mapped to the screen and read as gestures
// (gesture/: 1€-filtered, strokes, taps, buttons, the eraser, hover) and each stroke is walked
// over the object by the turtle with the current brush (device/stroke), live, sample by sample.
// Every finished stroke's skeleton is kept: the drawing's truth. The tablet's frame controls
// (pad events) do what the installation bound them to, in time order with the samples.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "calib/calib.hpp"
#include "device/canvas/canvas.hpp"
#include "device/stroke/stroke.hpp"
#include "gesture/gesture.hpp"
#include "hal/hal.hpp"
#include "host/values.hpp"

namespace furrow::host {

// The whole tablet area on a screen of this size.
calib::PenToScreen screen_mapping(const hal::PenDeviceInfo& info, Size screen);

// What a visitor's tools hear of the pen; each is optional. Part of the options, so a feeder
// opened again (a tablet plugged back in) hears the same.
struct FeederHooks {
  // At each touch: true keeps it from drawing (a tap on the tool strip, a stamp being placed,
  // the object being turned); its events still reach `gesture`.
  std::function<bool(const gesture::GestureEvent&)> claims;
  // At each touch that draws: the brush and spacing to draw it with (the tools' choice).
  std::function<void(Brush&, fx&)> brush;
  // Each stroke drawn, once finished.
  std::function<void(const Stroke&)> stroke_done;
  // Every gesture, after the feeder has drawn it.
  std::function<void(const gesture::GestureEvent&)> gesture;
  // A frame control's clear, undo or redo (a stroke under way ended first): done through the
  // tools' history. Without it a clear clears the ink and undo and redo do nothing.
  std::function<void(gesture::PadAction)> pad_action;
};

struct FeederOptions {
  hal::PenFilters filters;          // over the source's own (the pen settings' pen-filter, pressure-filter)
  gesture::GestureParams gestures;  // tap and long-press thresholds
  Brush brush{};                    // what strokes are drawn with (the eraser end erases with its widths)
  fx spacing{};                     // arc length between a stroke's points (0: the walker's)
  std::optional<StrokeParams> walk;  // the turtle's sub-steps; unset: fitted to the canvas's view
  FeederHooks hooks;
  gesture::PadActions pad_actions;  // what the tablet's frame controls do (none bound: nothing)
  std::optional<calib::Matrix> calibration;  // a pen display's (settings' calibration-matrix)
  // Each sample as read, with the device it came from, before it is drawn (a visitor's input kept).
  std::function<void(const hal::PenDeviceInfo&, const hal::PenSample&)> sample_read;
  // The finished strokes kept (finished_strokes) take at most about this much memory: past it
  // the oldest go (their ink stays), so a kiosk that is never reset does not grow for ever.
  // 0: none is kept (the visitor's tools keep them, in their history).
  size_t kept_strokes_budget_bytes = size_t(8) << 20;
  // A stroke's skeleton holds at most this many points (48 bytes each): a longer one goes on
  // as a new stroke from where it reached, so all of it is kept.
  int max_stroke_points = StrokeParams{}.max_points;
};

// Where the pen hovers, for the on-screen cursor (screen pixels).
struct HoverState {
  bool in_range = false;  // in proximity with the tip up
  fx x, y;
  bool eraser = false;
};

// Told of each stroke as it ends, after it is drawn and kept (the journal makes it durable).
using StrokeSink = std::function<void(const Stroke&)>;

// What the pen did, counted (a visitor's tools give taps and buttons their meaning), and what
// the tablet's frame controls did.
struct GestureCounts {
  uint64_t strokes = 0, taps = 0, long_presses = 0, button_presses = 0, tool_changes = 0, proximity_ins = 0;
  uint64_t pad_events = 0, pad_actions = 0;  // frame controls read, and the actions they did
};

class StrokeFeeder {
 public:
  StrokeFeeder(std::unique_ptr<hal::PenSource> source, Size screen, FeederOptions options = {});

  // Reads every sample due by now_us and draws what it produces.
  hal::SourceState pump(Canvas& canvas, int64_t now_us);
  // Ends a stroke left open (the recording ended or the pen went away).
  void finish(Canvas& canvas);
  // Pumps until the source has nothing more (for fast replays); throws if the source fails.
  void play_to_end(Canvas& canvas);

  hal::PenSource& source() { return *source_; }
  uint64_t samples_read() const { return samples_; }
  uint64_t strokes() const { return counts_.strokes; }
  const GestureCounts& counts() const { return counts_; }
  const HoverState& hover() const { return hover_; }
  // The pen is in range (hovering or drawing).
  bool pen_in_range() const { return gestures_ && gestures_->in_proximity(); }
  // The strokes finished since the ink was last cleared, in order: all of them, or the newest
  // that fit FeederOptions::kept_strokes_budget_bytes (none when it is 0).
  const std::vector<Stroke>& finished_strokes() const { return finished_; }
  size_t kept_strokes_bytes() const { return kept_bytes_; }
  // Lets the visitor's strokes go (a reset; the canvas clears the ink).
  void forget_strokes() {
    finished_.clear();
    kept_bytes_ = 0;
  }
  void on_stroke_end(StrokeSink sink) { sink_ = std::move(sink); }
  // Called with every gesture, after the feeder has drawn it.
  void on_gesture(std::function<void(const gesture::GestureEvent&)> f) { listener_ = std::move(f); }
  // The brush of strokes begun from now on.
  void set_brush(const Brush& brush, fx spacing) {
    options_.brush = brush;
    options_.spacing = spacing;
  }
  // The filters in force (the source's, the settings' over them, the defaults).
  const gesture::GestureFilters& filters() const { return filters_; }

 private:
  void follow_source_info();
  void on_event(Canvas& canvas, const gesture::GestureEvent& ev);
  void on_pad(Canvas& canvas, const hal::PadEvent& e);
  void begin_stroke(Canvas& canvas, const Brush& brush, const gesture::PenPoint& at);
  void end_stroke();
  void keep_to_budget();
  StrokeWalker& walker(Canvas& canvas);

  std::unique_ptr<hal::PenSource> source_;
  Size screen_;
  FeederOptions options_;
  hal::PenDeviceInfo info_;
  gesture::GestureFilters filters_;
  std::optional<gesture::PenGestures> gestures_;
  std::optional<StrokeWalker> walker_;
  const Canvas* walker_canvas_ = nullptr;
  const Field* walker_field_ = nullptr;
  std::vector<hal::PenSample> buffer_;
  std::vector<hal::PadEvent> pad_buffer_;
  std::vector<Stroke> finished_;
  size_t kept_bytes_ = 0;  // of finished_: the strokes and their points
  std::function<void(const gesture::GestureEvent&)> listener_;
  bool claimed_ = false;  // the touch under way draws nothing
  StrokeSink sink_;
  HoverState hover_;
  GestureCounts counts_;
  uint64_t samples_ = 0;
};

}  // namespace furrow::host
