// The kiosk's pen: a live tablet opened (and reopened) from its spec, or a recording replayed at
// its recorded pace, feeding strokes to the canvas. A tablet that is missing, unplugged or
// failing is waited for, with one journal line each time it goes away or comes back; a bad
// recording is an error.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "hal/input/input.hpp"
#include "hal/replay/replay.hpp"
#include "hal/settings/settings.hpp"
#include "host/stroke_feeder.hpp"

namespace furrow::host {

class PenConnection {
 public:
  // A recording (a replay source), played from the first pump.
  PenConnection(std::unique_ptr<hal::PenSource> recording, Size screen, FeederOptions options = {});
  // A tablet, opened at the first pump and reopened every reopen_interval_us while it fails.
  // The settings' filters go over the tablet's own.
  PenConnection(hal::input::SourceSpec spec, hal::settings::PenSettings settings, Size screen, FeederOptions options = {});

  static constexpr int64_t reopen_interval_us = 2'000'000;

  // Reads and draws what is due by now_us. Returns true when samples came. Throws CommandError
  // when a recording fails.
  bool pump(Canvas& canvas, int64_t now_us);
  // Ends a stroke left open.
  void finish(Canvas& canvas);
  // Told of each stroke once it has ended, whatever source it came from.
  void on_stroke_end(StrokeSink sink);
  // Told of every gesture as it happens (a tablet opened again hears the same).
  void on_gesture(std::function<void(const gesture::GestureEvent&)> listener);

  // Given a recording (the kiosk's --replay or the demo), not a spec.
  bool is_replay() const { return replaying_; }
  // A tablet (a spec naming a device backend), whose input never ends.
  bool is_device() const { return !replaying_ && spec_.is_device(); }
  // The source played to its end (a recording, given as such or by its spec).
  bool finished() const { return finished_; }
  // A visitor drew at least one stroke.
  bool has_strokes() const { return feeder_ && feeder_->strokes() > 0; }
  // The descriptor to wait on, or -1.
  int poll_fd() const { return feeder_ ? feeder_->source().poll_fd() : -1; }
  // When a recording's next sample is due on the caller's clock; -1 for a tablet or at the end.
  int64_t next_due_us() const { return feeder_ && !finished_ ? feeder_->source().next_due_us() : -1; }
  bool connected() const { return feeder_ != nullptr; }
  bool pen_in_range() const { return feeder_ && feeder_->pen_in_range(); }
  const StrokeFeeder* feeder() const { return feeder_.get(); }
  StrokeFeeder* feeder() { return feeder_.get(); }

 private:
  void try_open(int64_t now_us);
  void note_state(hal::SourceState state);

  std::unique_ptr<StrokeFeeder> feeder_;
  Size screen_;
  FeederOptions options_;
  bool replaying_ = false;
  bool finished_ = false;
  hal::input::SourceSpec spec_;
  hal::settings::PenSettings settings_;
  int64_t next_attempt_us_ = 0;
  std::string last_error_;
  StrokeSink sink_;
  std::function<void(const gesture::GestureEvent&)> gesture_listener_;
  bool waiting_ = false;  // the tablet went away; the source waits for it
};

}  // namespace furrow::host
