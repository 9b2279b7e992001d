#include "host/stroke_feeder.hpp"

#include "host/brushes.hpp"
#include "host/commands.hpp"

namespace furrow::host {

calib::PenToScreen screen_mapping(const hal::PenDeviceInfo& info, Size screen) {
  return calib::PenToScreen(gesture::full_area(info), screen.width, screen.height);
}

StrokeFeeder::StrokeFeeder(std::unique_ptr<hal::PenSource> source, Size screen, FeederOptions options)
    : source_(std::move(source)), screen_(screen), options_(std::move(options)) {
  buffer_.reserve(1024);
  follow_source_info();
}

// A source that finds its tablet later (auto) or reconnects to another has other ranges and
// another tablets file: the gestures start over with them.
void StrokeFeeder::follow_source_info() {
  if (gestures_ && source_->info() == info_) return;
  end_stroke();
  info_ = source_->info();
  hal::PenFilters chosen = source_->filters();
  chosen.merge(options_.filters);
  filters_ = gesture::GestureFilters::resolve(chosen);
  calib::PenToScreen mapping = screen_mapping(info_, screen_);
  if (options_.calibration) mapping.calibrate(*options_.calibration);
  gestures_.emplace(info_, mapping, filters_, options_.gestures);
}

StrokeWalker& StrokeFeeder::walker(Canvas& canvas) {
  // Fitted to the object: another model shown on the canvas gets a walker of its own.
  if (!walker_ || walker_canvas_ != &canvas || walker_field_ != &canvas.field()) {
    StrokeParams p;
    if (options_.walk) p = *options_.walk;
    else p.turtle.max_substep = turtle_step_for_view(canvas.field(), canvas.camera());
    p.max_points = options_.max_stroke_points;
    walker_.emplace(canvas, p);
    walker_canvas_ = &canvas;
    walker_field_ = &canvas.field();
  }
  return *walker_;
}

// The stroke's number seeds its noise, so a replay draws the same engraving.
void StrokeFeeder::begin_stroke(Canvas& canvas, const Brush& brush, const gesture::PenPoint& at) {
  walker(canvas).begin(brush, uint32_t(counts_.strokes), options_.spacing);
  walker_->to(at.x, at.y, at.pressure, at.t_us);
  ++counts_.strokes;
}

void StrokeFeeder::end_stroke() {
  if (!walker_ || !walker_->active()) return;
  walker_->end();
  Stroke done{walker_->brush(), walker_->seed(), walker_->points()};
  if (options_.hooks.stroke_done) options_.hooks.stroke_done(done);
  if (sink_) sink_(done);
  if (options_.kept_strokes_budget_bytes == 0) return;
  kept_bytes_ += stroke_bytes(done);
  finished_.push_back(std::move(done));
  keep_to_budget();
}

// The oldest strokes go in one batch, down to three quarters of the budget, so a full budget
// does not move the whole list at every stroke. The newest stroke always stays.
void StrokeFeeder::keep_to_budget() {
  if (kept_bytes_ <= options_.kept_strokes_budget_bytes || finished_.size() < 2) return;
  const size_t target = options_.kept_strokes_budget_bytes / 4 * 3;
  size_t drop = 0;
  while (drop + 1 < finished_.size() && kept_bytes_ > target) kept_bytes_ -= stroke_bytes(finished_[drop++]);
  finished_.erase(finished_.begin(), finished_.begin() + std::ptrdiff_t(drop));
}

void StrokeFeeder::on_event(Canvas& canvas, const gesture::GestureEvent& ev) {
  using gesture::GestureType;
  const gesture::PenPoint& at = ev.at;
  switch (ev.type) {
    case GestureType::stroke_begin: {
      claimed_ = options_.hooks.claims && options_.hooks.claims(ev);
      if (claimed_) break;
      if (options_.hooks.brush) options_.hooks.brush(options_.brush, options_.spacing);
      Brush brush = options_.brush;
      brush.style.eraser = brush.style.eraser || ev.tool == hal::PenTool::eraser;
      begin_stroke(canvas, brush, at);
      break;
    }
    case GestureType::stroke_point:
      if (claimed_ || !walker_ || !walker_->active()) break;
      walker_->to(at.x, at.y, at.pressure, at.t_us);
      if (walker_->full()) {
        const Brush brush = walker_->brush();
        end_stroke();
        begin_stroke(canvas, brush, at);
      }
      break;
    case GestureType::stroke_end: end_stroke(); break;
    case GestureType::tap: ++counts_.taps; break;
    case GestureType::long_press: ++counts_.long_presses; break;
    case GestureType::button_down: ++counts_.button_presses; break;
    case GestureType::tool_change: ++counts_.tool_changes; break;
    case GestureType::proximity_in: ++counts_.proximity_ins; break;
    case GestureType::hover:
    case GestureType::button_up:
    case GestureType::proximity_out: break;
  }
  hover_.in_range = ev.type != GestureType::proximity_out && !gestures_->in_stroke();
  hover_.x = at.x;
  hover_.y = at.y;
  hover_.eraser = ev.tool == hal::PenTool::eraser;
  if (options_.hooks.gesture) options_.hooks.gesture(ev);
  if (listener_) listener_(ev);
}

hal::SourceState StrokeFeeder::pump(Canvas& canvas, int64_t now_us) {
  buffer_.clear();
  pad_buffer_.clear();
  const hal::SourceState state = source_->read(buffer_, now_us);
  source_->read_pad(pad_buffer_);
  samples_ += buffer_.size();
  counts_.pad_events += pad_buffer_.size();
  follow_source_info();
  // Samples and frame controls in the order they happened (one clock), however many came at once.
  size_t next_pad = 0;
  for (const hal::PenSample& s : buffer_) {
    for (; next_pad < pad_buffer_.size() && pad_buffer_[next_pad].t_us < s.t_us; ++next_pad) on_pad(canvas, pad_buffer_[next_pad]);
    if (options_.sample_read) options_.sample_read(info_, s);
    gestures_->feed(s, [&](const gesture::GestureEvent& ev) { on_event(canvas, ev); });
  }
  for (; next_pad < pad_buffer_.size(); ++next_pad) on_pad(canvas, pad_buffer_[next_pad]);
  return state;
}

void StrokeFeeder::on_pad(Canvas& canvas, const hal::PadEvent& e) {
  const gesture::PadAction action = options_.pad_actions.action_for(e);
  if (action == gesture::PadAction::none) return;
  const bool tools = bool(options_.hooks.pad_action);
  if (!tools && action != gesture::PadAction::clear) return;
  // A stroke in progress ends first; a pen still down starts a new one at its next sample.
  gestures_->cut(e.t_us, [&](const gesture::GestureEvent& ev) { on_event(canvas, ev); });
  if (tools) {
    options_.hooks.pad_action(action);
  } else {
    // The skeletons go with the ink: what is kept is what the screen shows.
    canvas.clear_ink();
    forget_strokes();
  }
  ++counts_.pad_actions;
}

void StrokeFeeder::finish(Canvas& canvas) {
  gestures_->finish([&](const gesture::GestureEvent& ev) { on_event(canvas, ev); });
  end_stroke();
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
