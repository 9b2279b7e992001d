// The stroke pipeline: pen samples from a source are mapped to the screen (calib), segmented
// into strokes (gesture) and drawn on a canvas (the core); the tablet's frame controls do what
// the installation bound them to.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "calib/calib.hpp"
#include "device/canvas/canvas.hpp"
#include "gesture/gesture.hpp"
#include "hal/hal.hpp"
#include "host/values.hpp"

namespace furrow::host {

// The whole tablet area on a screen of this size.
calib::PenToScreen screen_mapping(const hal::PenDeviceInfo& info, Size screen);

class StrokeFeeder {
 public:
  StrokeFeeder(std::unique_ptr<hal::PenSource> source, Size screen, PenStyle style = {});
  void set_pad_actions(gesture::PadActions actions) { pad_actions_ = std::move(actions); }

  // Reads every sample due by now_us and draws what it produces.
  hal::SourceState pump(Canvas& canvas, int64_t now_us);
  // Ends a stroke left open (the recording ended or the pen went away).
  void finish(Canvas& canvas);
  // Pumps until the source has nothing more (for fast replays); throws if the source fails.
  void play_to_end(Canvas& canvas);

  hal::PenSource& source() { return *source_; }
  uint64_t samples_read() const { return samples_; }
  uint64_t strokes() const { return strokes_; }
  // Frame-control events read, and the actions they did.
  uint64_t pad_events() const { return pad_events_; }
  uint64_t pad_actions_done() const { return pad_actions_done_; }

 private:
  void on_event(Canvas& canvas, const gesture::StrokeEvent& ev);
  void on_pad(Canvas& canvas, const hal::PadEvent& e);
  std::unique_ptr<hal::PenSource> source_;
  gesture::StrokeSegmenter segmenter_;
  PenStyle style_;
  gesture::PadActions pad_actions_;
  std::vector<hal::PenSample> buffer_;
  std::vector<hal::PadEvent> pad_buffer_;
  uint64_t samples_ = 0, strokes_ = 0, pad_events_ = 0, pad_actions_done_ = 0;
};

}  // namespace furrow::host
