#include "host/kiosk/pen_connection.hpp"

#include <cstdio>

#include "host/commands.hpp"

namespace furrow::host {

PenConnection::PenConnection(std::unique_ptr<hal::PenSource> recording, Size screen, FeederOptions options)
    : feeder_(std::make_unique<StrokeFeeder>(std::move(recording), screen, options)),
      screen_(screen),
      options_(std::move(options)),
      replaying_(true) {}

PenConnection::PenConnection(hal::input::SourceSpec spec, hal::settings::PenSettings settings, Size screen,
                             FeederOptions options)
    : screen_(screen), options_(std::move(options)), spec_(std::move(spec)), settings_(std::move(settings)) {
  options_.filters.merge(hal::settings::filters(settings_));
}

void PenConnection::try_open(int64_t now_us) {
  next_attempt_us_ = now_us + reopen_interval_us;
  std::string error;
  std::unique_ptr<hal::PenSource> source = hal::settings::open_source(spec_.text, settings_, hal::input::DeviceOptions{},
                                                                      hal::ReplayOptions{}, error);
  if (!source) {
    if (error != last_error_) std::fprintf(stderr, "furrow: pen: %s (retrying)\n", error.c_str());
    last_error_ = error;
    return;
  }
  last_error_.clear();
  feeder_ = std::make_unique<StrokeFeeder>(std::move(source), screen_, options_);
  feeder_->on_stroke_end(sink_);
  feeder_->on_gesture(gesture_listener_);
}

void PenConnection::on_gesture(std::function<void(const gesture::GestureEvent&)> listener) {
  gesture_listener_ = std::move(listener);
  if (feeder_) feeder_->on_gesture(gesture_listener_);
}

void PenConnection::on_stroke_end(StrokeSink sink) {
  sink_ = std::move(sink);
  if (feeder_) feeder_->on_stroke_end(sink_);
}

// One line in the journal each time the tablet goes away or comes (back).
void PenConnection::note_state(hal::SourceState state) {
  const bool waiting = state == hal::SourceState::disconnected;
  if (waiting == waiting_) return;
  if (waiting) std::fprintf(stderr, "furrow: pen: waiting for a tablet (%s)\n", feeder_->source().error().c_str());
  else std::fprintf(stderr, "furrow: pen: %s\n", feeder_->source().info().name.c_str());
  waiting_ = waiting;
}

bool PenConnection::pump(Canvas& canvas, int64_t now_us) {
  if (finished_) return false;
  if (!feeder_) {
    if (replaying_ || now_us < next_attempt_us_) return false;
    try_open(now_us);
    if (!feeder_) return false;
  }
  const uint64_t before = feeder_->samples_read();
  const hal::SourceState state = feeder_->pump(canvas, now_us);
  const bool got = feeder_->samples_read() != before;
  switch (state) {
    case hal::SourceState::finished:
      feeder_->finish(canvas);
      finished_ = true;
      break;
    case hal::SourceState::disconnected:
      feeder_->finish(canvas);  // the stroke in progress is kept; the source waits for the device
      break;
    case hal::SourceState::failed:
      feeder_->finish(canvas);
      if (replaying_) throw CommandError(feeder_->source().error());
      std::fprintf(stderr, "furrow: pen: %s (reopening)\n", feeder_->source().error().c_str());
      feeder_.reset();
      waiting_ = false;
      next_attempt_us_ = now_us + reopen_interval_us;
      return got;
    case hal::SourceState::active:
      break;
  }
  if (!replaying_) note_state(state);
  return got;
}

void PenConnection::finish(Canvas& canvas) {
  if (feeder_) feeder_->finish(canvas);
}

}  // namespace furrow::host
