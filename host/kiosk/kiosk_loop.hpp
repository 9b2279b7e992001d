// The kiosk's main loop: the background appears band by band, then each turn of the loop reads
// the pen, paints a frame's budget of hatching, uploads what changed and presents it. Each job
// of a turn is a member of its own, so new jobs (the visitor's tools, idle and attract modes, the
// journal, the watchdog) join the turn without growing one function.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "device/hatch/hatch.hpp"
#include "host/display/display.hpp"
#include "host/motif_file.hpp"
#include "host/kiosk/attract.hpp"
#include "host/kiosk/idle.hpp"
#include "host/kiosk/orbit.hpp"
#include "host/kiosk/pen_connection.hpp"
#include "host/kiosk/stamps.hpp"
#include "host/kiosk/tools.hpp"
#include "host/kiosk/watchdog.hpp"
#include "host/session.hpp"

namespace furrow::host {

// A recording replayed on a live display holds no pause longer than this (a recording left
// running overnight plays on after two seconds); headless, pauses are skipped at once.
inline constexpr int64_t live_replay_max_pause_us = 2'000'000;

// What a benchmark watches of the loop: each frame as it is presented.
class LoopObserver {
 public:
  virtual ~LoopObserver() = default;
  // `slot_us`: when the refresh slot the frame waited for opened; `done_us`: when the present
  // call returned (the loop's monotonic clock).
  virtual void presented(int64_t slot_us, int64_t done_us) = 0;
  // The samples read since the last present changed nothing on screen (the pen off the object,
  // out of range): no present will show them.
  virtual void nothing_to_show() {}
  // Asked every turn: true ends the loop.
  virtual bool enough() const { return false; }
};

// The kiosk's canvas keeps skeleton points for a moment only: each skeleton has its owner (the
// history, the stroke walker, the hatching's, the stamp's), the hatching and a stamp take theirs
// from an empty skeleton after each increment (a frame's budget of turtle steps, a point or so
// each), and the loop drains it every turn. 256 KiB at 32 bytes a point.
inline CanvasLimits kiosk_canvas_limits() {
  CanvasLimits limits;
  limits.max_skeleton_points = 1 << 13;
  return limits;
}
// A visitor's stroke keeps at most this many points (48 bytes each, 384 KiB) before it goes on
// as a new stroke (FeederOptions::max_stroke_points): about 11,000 pixels drawn without a lift.
inline constexpr int kiosk_stroke_points = 1 << 13;

struct KioskLoopOptions {
  int threads = 0;               // background render threads; 0: one per core
  bool exit_when_done = false;   // quit once the recording has played and the hatching is painted
  bool user_may_quit = false;    // Esc and the close button quit (windowed development only)
  uint64_t stall_after_turns = 0;  // tests the watchdog: the loop hangs after this many turns
  // Headless, a recording is replayed on a simulated clock as fast as the machine goes; this
  // keeps the real clock (a benchmark of the loop with a display that presents).
  bool real_time = false;
  LoopObserver* observer = nullptr;
  // Without the pen near for this long the visitor has left: the kiosk resets (idle.hpp).
  int64_t idle_timeout_us = int64_t(default_idle_timeout_s) * 1'000'000;
  IdleListener* idle_listener = nullptr;
  VisitorTools* tools = nullptr;  // the tool strip shown over the frame; none: no strip
  StampPainter* stamps = nullptr;  // grown a frame's budget per turn
  // Drawn while idle, with the hint over it (none: the idle kiosk waits). The loop then listens
  // to the pen's gestures (PenConnection::on_gesture) for its proximity.
  AttractMode* attract = nullptr;
};

class KioskLoop final : public ModelTarget {
 public:
  // Everything given must outlive the loop.
  KioskLoop(Display& display, Session& session, PenConnection& pen, KioskLoopOptions options);

  // Renders the background, showing rows as they finish. False when asked to quit meanwhile.
  bool show_background();
  // The tools' model target: the switch is made at once, so the samples after the tap are
  // drawn on the new model; a quit asked meanwhile ends the loop.
  void show_model(size_t model) override { quit_ = !switch_model(model) || quit_; }
  // Shows another of the session's models now: its background row by row, then its own
  // drawing laid again from the history. False when asked to quit meanwhile.
  bool switch_model(size_t model);
  // Paints `motif` over the object, a frame's budget per turn (after show_background: start
  // points are chosen on the visible surface), paused while the object turns; its skeleton is
  // kept and laid again under the visitor's strokes on every view. `motif` must outlive the loop.
  void start_hatching(const Motif& motif, HatchParams params);
  const HatchPainter* painter() const { return painter_.get(); }
  const Underlay& hatch_skeleton() const { return hatch_skeleton_; }
  // Runs until quit (a signal, the user in a window, or done with exit_when_done).
  void run();
  // Ends a stroke left open and shows the last frame.
  void finish();

  // Display counters since the background was shown: what drawing cost.
  DisplayStats drawing_stats() const;

  // Turning the object (the tool strip's turn tool, a drag on the background).
  Turner& turner();
  // The strokes on the canvas now, in order: what a turned view lays again, what the gallery saves.
  StrokeList strokes() const;
  // The object turned to `view` at full quality, the strokes laid again (a restored journal's).
  void show_view(ViewAngles view);
  // A clean object in the starting view; the visitor's strokes go.
  void reset_visit();
  const IdleWatch& idle_watch() const { return idle_; }
  bool attracting() const { return options_.attract && options_.attract->active(); }

 private:
  bool quit_asked();
  bool render_background();
  int64_t now_us();
  bool pump_pen(int64_t now);        // true when samples came
  bool paint_hatching();             // true when an increment was painted
  void watch_idle(int64_t now);
  bool grow_stamp();                 // the same for a stamp
  void start_attract(int64_t now);
  void stop_attract();
  bool attract_turn(int64_t now);    // true when attract mode drew
  int64_t next_due_us() const;       // the pen's or attract mode's next sample
  bool turning() const;
  void show_changes();
  void show_tools();
  void show_full_card();
  void keep_hatching_to_bound();
  void present();
  PenCursor cursor() const;
  bool done(bool painting) const;
  void wait(bool painting, bool idle);

  Display& display_;
  Session& session_;
  Canvas& canvas_;
  PenConnection& pen_;
  std::unique_ptr<HatchPainter> painter_;
  // What the painter laid, laid again on a turned view and by undo.
  Underlay hatch_skeleton_;
  Brush hatch_brush_;
  KioskLoopOptions options_;
  bool headless_;
  // Headless, a recording is replayed against a simulated frame clock: as fast as the machine
  // goes, with uploads batched per frame as a real display would batch them.
  bool simulated_clock_;
  int64_t frame_us_;
  int64_t simulated_now_ = 0, simulated_step_ = 0;
  uint64_t turns_ = 0;
  DisplayStats before_drawing_{};
  std::unique_ptr<KioskTurn> turn_;
  IdleWatch idle_;
  std::vector<uint32_t> strip_pixels_, hint_pixels_;
  Watchdog watchdog_;
  bool quit_ = false;
  bool full_card_ = false;  // the hint layer holds the full drawing's card
};

}  // namespace furrow::host
