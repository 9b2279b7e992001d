#include "host/stroke_feeder.hpp"

#include "host/commands.hpp"

namespace furrow::host {

calib::PenToScreen screen_mapping(const hal::PenDeviceInfo& info, Size screen) {
  return calib::PenToScreen(gesture::full_area(info), screen.width, screen.height);
}

StrokeFeeder::StrokeFeeder(std::unique_ptr<hal::PenSource> source, Size screen, PenStyle style)
    : source_(std::move(source)),
      segmenter_(source_->info(), screen_mapping(source_->info(), screen)),
      style_(style) {
  buffer_.reserve(1024);
}

void StrokeFeeder::stroke_to(Canvas& canvas, const gesture::StrokeEvent& ev) {
  canvas.stroke_to(ev.x, ev.y, ev.pressure);
  if (sink_) stroke_.points.push_back({ev.x, ev.y, ev.pressure});
}

void StrokeFeeder::end_stroke(Canvas& canvas) {
  if (!canvas.in_stroke()) return;
  canvas.stroke_end();
  if (sink_) sink_(stroke_);
}

void StrokeFeeder::on_event(Canvas& canvas, const gesture::StrokeEvent& ev) {
  switch (ev.type) {
    case gesture::StrokeEventType::begin: {
      PenStyle style = style_;
      style.eraser = ev.eraser;
      canvas.stroke_begin(style);
      stroke_.style = style;
      stroke_.points.clear();
      stroke_to(canvas, ev);
      ++strokes_;
      break;
    }
    case gesture::StrokeEventType::point:
      if (canvas.in_stroke()) stroke_to(canvas, ev);
      break;
    case gesture::StrokeEventType::end:
      end_stroke(canvas);
      break;
  }
}

hal::SourceState StrokeFeeder::pump(Canvas& canvas, int64_t now_us) {
  buffer_.clear();
  const hal::SourceState state = source_->read(buffer_, now_us);
  samples_ += buffer_.size();
  for (const hal::PenSample& s : buffer_) segmenter_.feed(s, [&](const gesture::StrokeEvent& ev) { on_event(canvas, ev); });
  return state;
}

void StrokeFeeder::finish(Canvas& canvas) {
  segmenter_.finish([&](const gesture::StrokeEvent& ev) { on_event(canvas, ev); });
  end_stroke(canvas);
}

void StrokeFeeder::play_to_end(Canvas& canvas) {
  // A replay in fast pace hands everything over at once; a source that stays active yet gives
  // nothing twice in a row has nothing more to give.
  int idle_reads = 0;
  for (;;) {
    const uint64_t before = samples_;
    const hal::SourceState state = pump(canvas, INT64_MAX / 2);
    if (state == hal::SourceState::failed) {
      finish(canvas);
      throw CommandError(source_->error().empty() ? std::string("pen source failed") : source_->error());
    }
    if (state != hal::SourceState::active) break;
    idle_reads = samples_ == before ? idle_reads + 1 : 0;
    if (idle_reads >= 2) break;
  }
  finish(canvas);
}

}  // namespace furrow::host
