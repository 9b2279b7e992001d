#include "host/kiosk/kiosk_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "host/background_job.hpp"
#include "host/hatch_options.hpp"
#include "host/kiosk/hint.hpp"
#include "host/platform.hpp"

namespace furrow::host {

namespace {
void sleep_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

DisplayStats minus(const DisplayStats& a, const DisplayStats& b) {
  DisplayStats d;
  d.frames_presented = a.frames_presented - b.frames_presented;
  d.frames_with_upload = a.frames_with_upload - b.frames_with_upload;
  d.rects_uploaded = a.rects_uploaded - b.rects_uploaded;
  d.bytes_uploaded = a.bytes_uploaded - b.bytes_uploaded;
  d.full_frame_bytes = a.full_frame_bytes - b.full_frame_bytes;
  d.max_bytes_in_frame = a.max_bytes_in_frame;
  d.upload_us = a.upload_us - b.upload_us;
  d.present_us = a.present_us - b.present_us;
  d.pixels_sent = a.pixels_sent - b.pixels_sent;
  return d;
}
}  // namespace

KioskLoop::KioskLoop(Display& display, Session& session, PenConnection& pen, KioskLoopOptions options)
    : display_(display),
      session_(session),
      canvas_(session.canvas()),
      pen_(pen),
      options_(options),
      headless_(display.headless()),
      simulated_clock_(display.headless() && pen.is_replay() && !options.real_time),
      frame_us_(1000000 / display.refresh_hz()),
      simulated_step_(frame_us_),
      idle_(options.idle_timeout_us),
      watchdog_(options.stall_after_turns) {
  // The pen coming near stops attract mode before anything it does is drawn: a stroke begun in
  // the same read lands on the clean canvas.
  if (options_.attract)
    pen_.on_gesture([this](const gesture::GestureEvent& ev) {
      if (ev.type == gesture::GestureType::proximity_in) stop_attract();
    });
}

bool KioskLoop::quit_asked() { return quit_requested() || display_.poll_events(options_.user_may_quit) == DisplayEvent::quit; }

bool KioskLoop::render_background() {
  {
    BackgroundJob job(canvas_, options_.threads);
    std::vector<Rect> rows;
    while (!job.done()) {
      if (quit_asked()) {
        job.cancel();
        return false;
      }
      if (!display_.presenting()) {
        sleep_ms(5);
        continue;
      }
      rows.clear();
      job.take_finished(rows);
      for (const Rect& r : rows) {
        canvas_.compose_rows(r.y0, r.y1);
        display_.upload_rows(canvas_.framebuffer(), r.y0, r.y1);
      }
      if (display_.present_due(monotonic_us())) present();
      else display_.wait(10);
    }
    if (!job.wait()) return false;
  }
  display_.upload(canvas_.framebuffer(), canvas_.dirty());
  if (display_.presenting()) present();
  return true;
}

bool KioskLoop::show_background() {
  if (!render_background()) return false;
  before_drawing_ = display_.stats();
  watchdog_.ready();
  return true;
}

// The hatching belonged to the model before; a stamp growing was finished by the tools.
bool KioskLoop::switch_model(size_t model) {
  if (model == session_.shown() || !session_.show_model(model)) return true;
  if (painter_) painter_->cancel();
  if (options_.stamps) options_.stamps->set_model(session_.model());
  if (turn_) turn_->restart(session_.view());
  if (!render_background()) return false;
  if (options_.tools) {
    options_.tools->history().lay_ink(canvas_);
    options_.tools->changed();
  }
  display_.upload(canvas_.framebuffer(), canvas_.dirty());
  return true;
}

void KioskLoop::start_hatching(const Motif& motif, HatchParams params) {
  fit_hatch_to_view(params, session_.model(), session_.camera());
  painter_ = motif.is_polyline()
                 ? std::make_unique<HatchPainter>(canvas_, motif.polyline.data(), int(motif.polyline.size()), params)
                 : std::make_unique<HatchPainter>(canvas_, motif.lsystem, params);
  hatch_skeleton_.clear();
  hatch_brush_ = skeleton_brush(params);
  if (options_.tools) options_.tools->history().set_underlay(&hatch_skeleton_);
}

int64_t KioskLoop::now_us() {
  if (!simulated_clock_) return monotonic_us();
  simulated_now_ = simulated_now_ > INT64_MAX - simulated_step_ ? INT64_MAX : simulated_now_ + simulated_step_;
  return simulated_now_;
}

bool KioskLoop::pump_pen(int64_t now) { return pen_.pump(canvas_, now); }

// One frame's budget of turtle steps per turn, so the pen and the display stay responsive; a
// quarter of it while the pen is in range, so a sample waits at most half a millisecond or so
// for the loop (presents still come once a refresh, so the painting goes as fast). A visitor's
// first stroke on a live tablet stops it.
bool KioskLoop::paint_hatching() {
  if (!painter_ || painter_->finished() || turning()) return false;
  if (!pen_.is_replay() && pen_.has_strokes()) {
    painter_->cancel();
    return false;
  }
  canvas_.keep_skeleton(0);
  painter_->run(pen_.pen_in_range() ? HatchPainter::frame_budget / 4 : HatchPainter::frame_budget);
  keep_skeleton_pieces(canvas_, 0, hatch_brush_, hatch_skeleton_);
  canvas_.keep_skeleton(0);
  keep_hatching_to_bound();
  return true;
}

// The hatching's skeleton counts against the drawing's bound (visit.hpp): the visitor has what
// it leaves, and the painting stops at the bound.
void KioskLoop::keep_hatching_to_bound() {
  size_t bytes = 0;
  for (const Stroke& piece : hatch_skeleton_) bytes += History::stroke_bytes(piece);
  if (options_.tools) options_.tools->visit().set_underlay_bytes(bytes);
  const size_t bound = options_.tools ? options_.tools->visit().budget() : visit_drawing_budget_bytes;
  if (bytes < bound || painter_->finished()) return;
  painter_->cancel();
  std::fprintf(stderr, "furrow: the hatching stops at %d motifs: its skeleton reached the drawing's bound (%zu KiB)\n",
               painter_->progress().motifs_done, bound >> 10);
}

bool KioskLoop::grow_stamp() { return options_.stamps && options_.stamps->grow(); }

// The hint lies over the clean frame, clear of the tool strip, while attract mode draws.
void KioskLoop::start_attract(int64_t now) {
  if (!options_.attract) return;
  full_card_ = false;  // its card goes: the visitor's drawing has
  const Rect where = hint_place(session_.size(), options_.tools ? options_.tools->strip().area() : Rect{});
  if (!where.empty()) {
    paint_hint(where, canvas_.framebuffer(), canvas_.width(), hint_pixels_);
    display_.set_overlay(hint_pixels_.data(), where, OverlayLayer::hint);
  }
  options_.attract->start(now);
}

// A clean canvas for the visitor: what attract mode drew goes with the hint.
void KioskLoop::stop_attract() {
  if (!attracting()) return;
  options_.attract->stop();
  canvas_.clear_ink();
  display_.set_overlay(nullptr, Rect{}, OverlayLayer::hint);
}

// Attract mode's turn, unless the pen is near: then it stops and the canvas is clean.
bool KioskLoop::attract_turn(int64_t now) {
  if (pen_.pen_in_range()) stop_attract();
  return attracting() && options_.attract->turn(now);
}

// What the simulated clock may skip to: the pen's next sample, attract mode's, or (with attract
// mode to begin, the pen away) the idle timeout, whichever comes first.
int64_t KioskLoop::next_due_us() const {
  int64_t due = pen_.next_due_us();
  const auto sooner = [&due](int64_t t) {
    if (t >= 0 && (due < 0 || t < due)) due = t;
  };
  if (attracting()) sooner(options_.attract->next_due_us());
  if (options_.attract && !idle_.idle() && !pen_.pen_in_range()) sooner(idle_.last_near_us() + idle_.timeout_us());
  return due;
}

// The pen's cursor where it hovers (hidden while it draws, and out of range).
PenCursor KioskLoop::cursor() const {
  PenCursor c;
  const StrokeFeeder* f = pen_.feeder();
  // While the object turns the screen shows a view the display keeps no frame of to mend the
  // cursor's place from: no cursor then.
  if (!f || !f->hover().in_range || turning()) return c;
  c.visible = true;
  c.x = f->hover().x;
  c.y = f->hover().y;
  c.eraser = f->hover().eraser;
  return c;
}

void KioskLoop::present() {
  const int64_t slot = display_.slot_us();
  display_.present();
  if (options_.observer) options_.observer->presented(slot, monotonic_us());
}

// The strip painted again when its look changed (a pick, undo's availability).
void KioskLoop::show_tools() {
  if (!options_.tools || !options_.tools->take_strip_changed()) return;
  options_.tools->strip().paint(options_.tools->state(), strip_pixels_);
  display_.set_overlay(strip_pixels_.data(), options_.tools->strip().area());
}

// While the drawing is at its bound, after a stroke it refused, a card says what makes room
// (the strip marks undo and clear).
void KioskLoop::show_full_card() {
  const bool full = options_.tools && options_.tools->state().drawing_full && !attracting();
  if (full == full_card_) return;
  full_card_ = full;
  const Rect where = full ? hint_place(session_.size(), options_.tools->strip().area(), full_drawing_hint_text) : Rect{};
  if (where.empty()) {
    display_.set_overlay(nullptr, Rect{}, OverlayLayer::hint);
    return;
  }
  paint_hint(where, canvas_.framebuffer(), canvas_.width(), hint_pixels_, full_drawing_hint_text);
  display_.set_overlay(hint_pixels_.data(), where, OverlayLayer::hint);
}

void KioskLoop::show_changes() {
  show_full_card();
  show_tools();
  display_.upload(canvas_.framebuffer(), canvas_.dirty());
  display_.set_cursor(cursor());
  if (display_.presenting() && display_.present_due(monotonic_us())) present();
}

// Done: the recording has played and the hatching is painted (with a tablet, whose input never
// ends: the hatching is painted).
bool KioskLoop::done(bool painting) const {
  if (!options_.exit_when_done || painting) return false;
  return pen_.finished() || (pen_.is_device() && painter_ != nullptr);
}

void KioskLoop::wait(bool painting, bool idle) {
  // Headless, a quiet stretch of a recording is skipped at once: the next turn's clock is when
  // the next sample is due. Frame steps again once samples come.
  if (simulated_clock_) {
    const int64_t due = next_due_us();
    simulated_step_ = idle && due > simulated_now_ ? std::max(frame_us_, due - simulated_now_) : frame_us_;
  }
  if (painting) return;  // the next increment comes with the next frame
  const bool reading = (pen_.connected() && !pen_.finished()) || attracting();
  if (display_.presenting()) {
    // A change waits for its refresh slot, the pen heard meanwhile; with nothing to show, the
    // pen wakes the loop (a source without a descriptor is looked at every 4 ms).
    const int64_t idle_us = reading ? 4000 : 50000;
    const int64_t until = display_.needs_present() ? std::min(display_.until_present_us(monotonic_us()), idle_us) : idle_us;
    display_.wait(int((until + 999) / 1000), pen_.poll_fd());
  } else if (!simulated_clock_) {
    sleep_ms(pen_.connected() ? 4 : 50);
  } else if (simulated_clock_ && pen_.finished()) {
    sleep_ms(50);  // the recording has played: nothing will come, so do not spin
  }
}

void KioskLoop::run() {
  while (!quit_requested()) {
    // Headless there is no window system to listen to; look now and then for form's sake.
    if (!headless_ || (turns_++ & 63) == 0) {
      if (display_.poll_events(options_.user_may_quit) == DisplayEvent::quit) break;
    }
    if (display_.take_reset()) {
      display_.upload_all(canvas_.framebuffer());
      if (options_.tools) options_.tools->changed();
    }
    // The idle watch looks before the pen is read: a replay's quiet stretch is skipped in one
    // step, and the time it spans has passed before the next sample comes.
    const int64_t now = now_us();
    watch_idle(now);
    const bool samples = pump_pen(now);
    if (quit_) break;
    const bool attracted = attract_turn(now);
    const bool hatched = paint_hatching();
    const bool painted = grow_stamp() || hatched || attracted;
    if (turn_) turn_->frame(now);
    // Every skeleton has its owner by now (the history, the hatching's, the stamp's): the canvas
    // need keep none, and stays within kiosk_canvas_limits().
    canvas_.keep_skeleton(0);
    const bool painting = (painter_ && !painter_->finished() && !turning()) ||
                          (options_.stamps && options_.stamps->growing()) || (attracting() && options_.attract->painting());
    show_changes();
    if (options_.observer && samples && !display_.needs_present()) options_.observer->nothing_to_show();
    if (done(painting) || (options_.observer && options_.observer->enough())) break;
    watchdog_.turn(pen_.feeder() ? pen_.feeder()->strokes() : 0);
    wait(painting, !samples && !painted);
  }
}

void KioskLoop::finish() {
  // Quitting mid-stroke keeps what was drawn.
  pen_.finish(canvas_);
  display_.upload(canvas_.framebuffer(), canvas_.dirty());
  display_.set_cursor(PenCursor{});
  if (display_.presenting()) present();
}

Turner& KioskLoop::turner() {
  if (!turn_) {
    turn_ = std::make_unique<KioskTurn>(canvas_, session_.view(), [this] { return strokes(); }, display_, options_.threads);
  }
  return *turn_;
}

// The history's strokes when there are tools (an undone stroke stays hidden on every view;
// the hatching is its underlay), else the hatching's and every finished one.
StrokeList KioskLoop::strokes() const {
  if (options_.tools) return options_.tools->history().in_force();
  StrokeList all;
  for (const Stroke& piece : hatch_skeleton_) all.push_back(&piece);
  if (const StrokeFeeder* f = pen_.feeder())
    for (const Stroke& s : f->finished_strokes()) all.push_back(&s);
  return all;
}

bool KioskLoop::turning() const { return turn_ && turn_->turning(); }

void KioskLoop::show_view(ViewAngles view) {
  turner();
  turn_->reset(view);
}

void KioskLoop::reset_visit() {
  stop_attract();
  if (painter_) painter_->cancel();
  hatch_skeleton_.clear();
  pen_.finish(canvas_);
  if (StrokeFeeder* f = pen_.feeder()) f->forget_strokes();
  if (options_.stamps) options_.stamps->reset();
  if (options_.tools) options_.tools->reset();
  // Every model's drawing is gone; the first model comes back.
  quit_ = !switch_model(0) || quit_;
  if (turn_ && !(turn_->view() == session_.view())) turn_->reset(session_.view());
  canvas_.clear_ink();
}

// The visitor left: the listeners hear of it while the canvas still shows their work (it is
// saved), then a clean object and view, then attract mode begins.
void KioskLoop::watch_idle(int64_t now) {
  const IdleEvent e = idle_.update(now, pen_.pen_in_range());
  if (e == IdleEvent::idle_reset) {
    pen_.finish(canvas_);  // a stroke left open is the visitor's too
    if (options_.idle_listener) options_.idle_listener->idle_reset();
    reset_visit();
    start_attract(now);
  } else if (e == IdleEvent::visitor_arrived) {
    stop_attract();
    if (options_.idle_listener) options_.idle_listener->visitor_arrived();
  }
}

DisplayStats KioskLoop::drawing_stats() const { return minus(display_.stats(), before_drawing_); }

}  // namespace furrow::host
