// The stroke pipeline: pen samples from a source are mapped to the screen (calib), segmented
// into strokes (gesture) and drawn on a canvas (the core).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "calib/calib.hpp"
#include "device/canvas/canvas.hpp"
#include "gesture/gesture.hpp"
#include "hal/hal.hpp"
#include "host/values.hpp"

namespace furrow::host {

// A finished stroke as the canvas was given it: the style and the points (pixels, pressure).
struct StrokePoint {
  fx x, y, pressure;
};
struct CommittedStroke {
  PenStyle style;
  std::vector<StrokePoint> points;
};
// Told of each stroke once it has ended (the kiosk's journal).
using StrokeSink = std::function<void(const CommittedStroke&)>;

// The whole tablet area on a screen of this size.
calib::PenToScreen screen_mapping(const hal::PenDeviceInfo& info, Size screen);

class StrokeFeeder {
 public:
  StrokeFeeder(std::unique_ptr<hal::PenSource> source, Size screen, PenStyle style = {});

  // Reads every sample due by now_us and draws what it produces.
  hal::SourceState pump(Canvas& canvas, int64_t now_us);
  // Ends a stroke left open (the recording ended or the pen went away).
  void finish(Canvas& canvas);
  // Pumps until the source has nothing more (for fast replays); throws if the source fails.
  void play_to_end(Canvas& canvas);

  void on_stroke_end(StrokeSink sink) { sink_ = std::move(sink); }

  hal::PenSource& source() { return *source_; }
  uint64_t samples_read() const { return samples_; }
  uint64_t strokes() const { return strokes_; }

 private:
  void on_event(Canvas& canvas, const gesture::StrokeEvent& ev);
  void stroke_to(Canvas& canvas, const gesture::StrokeEvent& ev);
  void end_stroke(Canvas& canvas);
  std::unique_ptr<hal::PenSource> source_;
  gesture::StrokeSegmenter segmenter_;
  PenStyle style_;
  std::vector<hal::PenSample> buffer_;
  StrokeSink sink_;
  CommittedStroke stroke_;  // the points so far, kept only for a sink
  uint64_t samples_ = 0, strokes_ = 0;
};

}  // namespace furrow::host
