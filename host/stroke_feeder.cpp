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

void StrokeFeeder::on_event(Canvas& canvas, const gesture::StrokeEvent& ev) {
  switch (ev.type) {
    case gesture::StrokeEventType::begin: {
      PenStyle style = style_;
      style.eraser = ev.eraser;
      canvas.stroke_begin(style);
      canvas.stroke_to(ev.x, ev.y, ev.pressure);
      ++strokes_;
      break;
    }
    case gesture::StrokeEventType::point:
      if (canvas.in_stroke()) canvas.stroke_to(ev.x, ev.y, ev.pressure);
      break;
    case gesture::StrokeEventType::end:
      if (canvas.in_stroke()) canvas.stroke_end();
      break;
  }
}

hal::SourceState StrokeFeeder::pump(Canvas& canvas, int64_t now_us) {
  buffer_.clear();
  pad_buffer_.clear();
  const hal::SourceState state = source_->read(buffer_, now_us);
  source_->read_pad(pad_buffer_);
  samples_ += buffer_.size();
  pad_events_ += pad_buffer_.size();
  // Samples and frame controls in the order they happened (one clock), however many came at once.
  size_t next_pad = 0;
  for (const hal::PenSample& s : buffer_) {
    for (; next_pad < pad_buffer_.size() && pad_buffer_[next_pad].t_us < s.t_us; ++next_pad) on_pad(canvas, pad_buffer_[next_pad]);
    segmenter_.feed(s, [&](const gesture::StrokeEvent& ev) { on_event(canvas, ev); });
  }
  for (; next_pad < pad_buffer_.size(); ++next_pad) on_pad(canvas, pad_buffer_[next_pad]);
  return state;
}

void StrokeFeeder::on_pad(Canvas& canvas, const hal::PadEvent& e) {
  switch (pad_actions_.action_for(e)) {
    case gesture::PadAction::none:
      return;
    case gesture::PadAction::clear:
      // A stroke in progress ends first; a pen still down starts a new one at its next sample.
      segmenter_.finish([&](const gesture::StrokeEvent& ev) { on_event(canvas, ev); });
      canvas.clear_ink();
      break;
  }
  ++pad_actions_done_;
}

void StrokeFeeder::finish(Canvas& canvas) {
  segmenter_.finish([&](const gesture::StrokeEvent& ev) { on_event(canvas, ev); });
  if (canvas.in_stroke()) canvas.stroke_end();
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
