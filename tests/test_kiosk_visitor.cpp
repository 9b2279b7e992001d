// The kiosk between and during visits: a drag turns the object (yaw follows the pen, pitch is
// held so the object cannot be lost), the strokes laid again from their skeletons on the turned
// view stay on the surface and what now faces away stays hidden; the idle watch resets after
// the timeout and not before, and the pen coming near stops attract mode in the same frame.
// The kiosk's turning shows a coarse frame while the pen moves and the full view once it has
// rested 100 ms (not only on release); motif hatching is laid again on the turned view.
// The clock is virtual throughout (microseconds given by the test).
#include <cmath>
#include <cstdint>
#include <memory>

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "device/stroke/stroke.hpp"
#include "hal/replay/replay.hpp"
#include "hal/settings/settings.hpp"
#include "host/commands.hpp"
#include "host/frame_hash.hpp"
#include "host/hatch_options.hpp"
#include "host/kiosk/attract.hpp"
#include "host/kiosk/hint.hpp"
#include "host/kiosk/history.hpp"
#include "host/kiosk/idle.hpp"
#include "host/kiosk/journal.hpp"
#include "host/kiosk/kiosk_loop.hpp"
#include "host/kiosk/orbit.hpp"
#include "host/motif_file.hpp"
#include "host/recordings.hpp"
#include "tests/support/files.hpp"

using namespace furrow;
using furrow::host::IdleEvent;
using furrow::host::IdleWatch;
using furrow::host::OrbitDrag;
using furrow::host::ViewAngles;

namespace {

constexpr int W = 320, H = 240;
const Sphere unit_sphere({fx{}, fx{}, fx{}}, fx::from_int(1));

double d(fx v) { return v.raw / 65536.0; }
fx px(double v) { return fx::from_raw(int32_t(std::lround(v * 65536))); }

std::unique_ptr<Canvas> make_canvas(const Field& field, ViewAngles view) {
  const Camera cam = Camera::framing(field.bounds(), view.yaw, view.pitch, W, H);
  auto c = std::make_unique<Canvas>(field, cam);
  c->render_background_rows(0, H);
  c->finish_background();
  c->dirty().clear();
  return c;
}

int inked_pixels(const Canvas& c) {
  int n = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) n += c.ink().at(x, y) != 0;
  return n;
}

// A stroke drawn across the middle of the front view.
Stroke front_stroke(Canvas& c) {
  StrokeParams p;
  const Camera& cam = c.camera();
  p.turtle.max_substep = cam.pixel_size_at(dot(vec3{} - cam.eye(), cam.forward())) * 3 / 2;
  StrokeWalker w(c, p);
  w.begin(Brush{}, 0);
  for (int i = 0; i <= 40; ++i) w.to(px(110 + 2.5 * i), px(100 + 1.0 * i), fx::ratio(3, 4), int64_t(i) * 5000);
  w.end();
  return Stroke{w.brush(), w.seed(), w.points()};
}

// A drag turns the view: to the right lowers the yaw, a whole screen width is half a turn,
// downwards raises the eye, and pitch stops at the limit however far the pen goes.
void a_drag_turns_the_view_and_pitch_is_held(void**) {
  const ViewAngles start{fx::from_int(20), fx::from_int(10)};
  OrbitDrag drag;
  drag.begin(start, 1920, 900, 500);
  assert_true(drag.active());
  ViewAngles v = drag.drag(900 + 480, 500);
  assert_int_equal(v.yaw.raw, fx::from_int(20 - 45).raw);
  assert_int_equal(v.pitch.raw, start.pitch.raw);
  v = drag.drag(900 - 1920, 500);  // half a turn the other way: yaw wraps to [-180, 180)
  assert_int_equal(v.yaw.raw, fx::from_int(200 - 360).raw);
  v = drag.drag(900, 500 + 5000);
  assert_int_equal(v.pitch.raw, fx::from_int(host::orbit_max_pitch).raw);
  v = drag.end(900, 500 - 5000);
  assert_int_equal(v.pitch.raw, fx::from_int(-host::orbit_max_pitch).raw);
  assert_false(drag.active());
}

// Turned a quarter of the way round by a drag, every skeleton point that faces the new eye is
// seen at the surface's depth at its pixel (within a pixel or two), so the ink lies on the
// surface; turned half round, every point lies behind the surface and no pixel is inked.
void turning_keeps_the_strokes_on_the_surface(void**) {
  const ViewAngles start{fx::from_int(20), fx::from_int(15)};
  auto front = make_canvas(unit_sphere, start);
  const Stroke s = front_stroke(*front);
  assert_true(s.points.size() > 20);

  OrbitDrag drag;
  drag.begin(start, W, 100, 100);
  host::OrbitView orbit(*front);
  const uint32_t* coarse = orbit.preview(drag.drag(100 - W / 4, 120), {&s}, 2);
  assert_non_null(coarse);
  orbit.settle(drag.view(), {&s}, 2);
  Canvas* quarter = front.get();
  const Camera& cam = quarter->camera();
  // The object keeps its place and size: the centre pixel still shows it.
  assert_int_not_equal(quarter->surface().depth[size_t(H / 2) * W + W / 2], depth_none);
  int facing = 0;
  for (const StrokePoint& p : s.points) {
    // Facing the eye at 60 degrees or less: a pixel's width then spans under two pixel sizes of depth.
    if (dot(p.normal, normalize(cam.eye() - p.point)) <= fx::ratio(1, 2)) continue;
    const Projected q = cam.project(p.point);
    const int x = int(d(q.x)), y = int(d(q.y));
    assert_true(x >= 0 && x < W && y >= 0 && y < H);
    const int32_t surface = quarter->surface().depth[size_t(y) * W + x];
    assert_int_not_equal(surface, depth_none);
    const double off = std::fabs(d(q.depth) - d(fx::from_raw(surface))) / d(cam.pixel_size_at(q.depth));
    if (off >= 2.0) print_error("off %.3f at %d,%d\n", off, x, y);
    assert_true(off < 2.0);
    ++facing;
  }
  assert_true(facing > int(s.points.size()) / 4);
  assert_true(inked_pixels(*quarter) > 0);

  orbit.settle(drag.end(100 - W, 100), {&s}, 2);
  Canvas* behind = front.get();
  assert_int_equal(inked_pixels(*behind), 0);
  for (const StrokePoint& p : s.points) {
    const Projected q = behind->camera().project(p.point);
    const int x = int(d(q.x)), y = int(d(q.y));
    if (x < 0 || x >= W || y < 0 || y >= H) continue;
    const int32_t surface = behind->surface().depth[size_t(y) * W + x];
    if (surface != depth_none) assert_true(q.depth.raw > surface);
  }
}

constexpr int64_t second = 1'000'000;

// No reset while the pen comes near now and then; one reset a timeout after it was last near,
// not a microsecond before; none again while it stays away.
void idle_reset_fires_after_the_timeout_and_not_before(void**) {
  IdleWatch watch(90 * second);
  assert_int_equal(int(watch.update(0, false)), int(IdleEvent::none));
  for (int64_t t = second; t < 300 * second; t += 60 * second)
    assert_int_equal(int(watch.update(t, true)), int(IdleEvent::none));
  const int64_t last = watch.last_near_us();
  for (int64_t t = last + second / 60; t < last + 90 * second; t += second / 60)
    assert_int_equal(int(watch.update(t, false)), int(IdleEvent::none));
  assert_int_equal(int(watch.update(last + 90 * second - 1, false)), int(IdleEvent::none));
  assert_false(watch.idle());
  assert_int_equal(int(watch.update(last + 90 * second, false)), int(IdleEvent::idle_reset));
  assert_true(watch.idle());
  for (int64_t t = last + 91 * second; t < last + 3600 * second; t += 7 * second)
    assert_int_equal(int(watch.update(t, false)), int(IdleEvent::none));
}

// While idle, the first frame with the pen near reports the visitor (attract mode stops then),
// and a new idle period starts from the pen's leaving.
void the_pen_coming_near_stops_attract_mode_in_one_frame(void**) {
  IdleWatch watch(10 * second);
  watch.update(0, false);
  assert_int_equal(int(watch.update(10 * second, false)), int(IdleEvent::idle_reset));
  const int64_t frame = second / 60;
  int64_t t = 10 * second;
  for (int i = 0; i < 100; ++i) assert_int_equal(int(watch.update(t += frame, false)), int(IdleEvent::none));
  assert_int_equal(int(watch.update(t += frame, true)), int(IdleEvent::visitor_arrived));
  assert_false(watch.idle());
  assert_int_equal(int(watch.update(t += frame, true)), int(IdleEvent::none));
  const int64_t left = t;
  assert_int_equal(int(watch.update(left + 10 * second - 1, false)), int(IdleEvent::none));
  assert_int_equal(int(watch.update(left + 10 * second, false)), int(IdleEvent::idle_reset));
}

// A recording file of the test pen (a 1600x1200 tablet), opened and its header written: the
// samples follow.
FILE* start_recording(const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "w");
  assert_non_null(f);
  std::fprintf(f, "furrow-pen 1\ndevice test pen\nx 0 1600 100\ny 0 1200 100\npressure 0 1023 0\n"
                  "tilt_x -64 63 1\ntilt_y -64 63 1\nsamples\n");
  return f;
}

// A recording: a stroke, the pen away for `away_s` seconds, then a second stroke lower down.
// `touch_at_once`: the second stroke's first sample already touches (no hover before it).
std::string write_visits(int away_s, bool touch_at_once = false) {
  const std::string path = std::string(FURROW_BINARY_DIR) + "/test_kiosk_visits_" + std::to_string(away_s) +
                           (touch_at_once ? "_touch" : "") + ".fpen";
  FILE* f = start_recording(path);
  int64_t t = 0;
  auto stroke = [&](int y) {
    if (!touch_at_once || y == 560) std::fprintf(f, "%lld 600 %d 0 0 0 p r\n", (long long)t, y);
    for (int i = 0; i <= 40; ++i) std::fprintf(f, "%lld %d %d 700 0 0 p rd\n", (long long)(t += 5000), 600 + 10 * i, y);
    std::fprintf(f, "%lld 1000 %d 0 0 0 p r\n", (long long)(t += 5000), y);
    std::fprintf(f, "%lld 0 0 0 0 0 - -\n", (long long)(t += 5000));
  };
  stroke(560);
  t += int64_t(away_s) * second;
  stroke(680);
  std::fclose(f);
  return path;
}

struct CountingListener : host::IdleListener {
  int resets = 0, arrivals = 0;
  int ink_at_reset = -1;
  const Canvas* canvas = nullptr;
  void idle_reset() override {
    ++resets;
    ink_at_reset = 0;
    for (int y = 0; y < canvas->height(); ++y)
      for (int x = 0; x < canvas->width(); ++x) ink_at_reset += canvas->ink().at(x, y) != 0;
  }
  void visitor_arrived() override { ++arrivals; }
};

// Inked pixels of the canvas in rows [y0, y1) (the first stroke is at row 56, the second at 68).
int inked_in_rows(const Canvas& c, int y0, int y1) {
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < c.width(); ++x) n += c.ink().at(x, y) != 0;
  return n;
}

// The sphere at 160x120 on a headless window, with the recording at `path` replayed on the
// loop's clock (pauses kept unless `max_pause_us`).
struct SphereReplay {
  static constexpr host::Size size{160, 120};
  std::unique_ptr<host::Display> display;
  host::Session session{host::Model::load("builtin:sphere"), size, host::default_view};
  std::unique_ptr<host::PenConnection> pen;
  SphereReplay(const std::string& path, int64_t max_pause_us = 0, host::PresentPath present = host::PresentPath::automatic) {
    setenv("SDL_VIDEODRIVER", "dummy", 1);
    host::DisplayOptions d;
    d.fullscreen = false;
    d.window_width = size.width;
    d.window_height = size.height;
    d.present = present;
    std::string error;
    display = host::Display::open(d, error);
    assert_non_null(display.get());
    assert_true(display->create_frame(size.width, size.height, error));
    hal::ReplayOptions ro;
    ro.pace = hal::ReplayPace::realtime;
    ro.max_pause_us = max_pause_us;
    auto source = hal::open_replay_file(path, ro, error);
    assert_non_null(source.get());
    pen = std::make_unique<host::PenConnection>(std::move(source), size);
  }
};

// The whole kiosk loop on a headless display, the recording replayed on its simulated clock:
// the pen away for 5 s resets a kiosk with a 3 s timeout once (the listener hears of it while
// the first stroke's ink is still there, to be saved; then it goes and the second stroke is
// drawn on the clean object), and a 6 s
// timeout never fires, both strokes staying.
void the_loop_resets_after_the_idle_timeout_and_not_before(void**) {
  for (int timeout_s : {3, 6}) {
    SphereReplay k(write_visits(5));
    auto& display = k.display;
    host::Session& session = k.session;
    host::PenConnection& pen = *k.pen;
    CountingListener listener;
    listener.canvas = &session.canvas();
    host::KioskLoopOptions o;
    o.exit_when_done = true;
    o.threads = 2;
    o.idle_timeout_us = int64_t(timeout_s) * second;
    o.idle_listener = &listener;
    host::KioskLoop loop(*display, session, pen, o);
    assert_true(loop.show_background());
    loop.run();
    loop.finish();
    const Canvas& c = session.canvas();
    const int first = inked_in_rows(c, 45, 62), second_stroke = inked_in_rows(c, 63, 80);
    assert_true(second_stroke > 0);
    if (timeout_s == 3) {
      assert_int_equal(listener.resets, 1);
      assert_true(listener.ink_at_reset > 0);
      assert_int_equal(first, 0);
    } else {
      assert_int_equal(listener.resets, 0);
      assert_true(first > 0);
    }
  }
}

// A visit for attract mode: a stroke, the pen away for 5 s, then the pen back hovering for
// 100 ms (no touch) before a second stroke lower down, and away.
std::string write_return_visit() {
  const std::string path = std::string(FURROW_BINARY_DIR) + "/test_kiosk_return_visit.fpen";
  FILE* f = start_recording(path);
  int64_t t = 0;
  auto stroke = [&](int y) {
    for (int i = 0; i <= 40; ++i) std::fprintf(f, "%lld %d %d 700 0 0 p rd\n", (long long)(t += 5000), 600 + 10 * i, y);
    std::fprintf(f, "%lld 1000 %d 0 0 0 p r\n", (long long)(t += 5000), y);
    std::fprintf(f, "%lld 0 0 0 0 0 - -\n", (long long)(t += 5000));
  };
  std::fprintf(f, "0 600 560 0 0 0 p r\n");
  stroke(560);
  t += 5 * second;
  for (int i = 0; i < 20; ++i) std::fprintf(f, "%lld 300 300 0 0 0 p r\n", (long long)(t += 5000));
  stroke(680);
  std::fclose(f);
  return path;
}

// Looks at the kiosk after every turn of its loop (asked whether it has had enough).
struct TurnProbe : host::LoopObserver {
  const host::KioskLoop* loop = nullptr;
  const host::PenConnection* pen = nullptr;
  const Canvas* canvas = nullptr;
  mutable int most_ink_attracting = 0, turns_attracting = 0;
  mutable bool arrived = false, attracting_at_arrival = true;
  mutable uint64_t hash_at_arrival = 0;
  // What the window showed on the 30th turn attracting, against the canvas: pixels that differ
  // inside the hint's card and outside it.
  host::Display* display = nullptr;
  mutable int card_differs = -1, elsewhere_differs = -1;
  void presented(int64_t, int64_t) override {}
  void compare_window() const {
    const int w = canvas->width(), h = canvas->height();
    std::vector<uint32_t> shown;
    std::string error;
    if (!display->read_back(shown, error)) fail_msg("%s", error.c_str());
    const Rect card = host::hint_place({w, h}, Rect{});
    card_differs = elsewhere_differs = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const bool differs = shown[size_t(y) * w + x] != canvas->framebuffer()[size_t(y) * w + x];
        (x >= card.x0 && x < card.x1 && y >= card.y0 && y < card.y1 ? card_differs : elsewhere_differs) += differs;
      }
  }
  bool enough() const override {
    const int w = canvas->width(), h = canvas->height();
    if (loop->attracting()) {
      if (++turns_attracting == 30) compare_window();
      most_ink_attracting = std::max(most_ink_attracting, inked_in_rows(*canvas, 0, h));
    }
    if (pen->pen_in_range() && turns_attracting > 0 && !arrived) {
      arrived = true;
      attracting_at_arrival = loop->attracting();
      hash_at_arrival = host::frame_hash(canvas->framebuffer(), w, h);
    }
    return false;
  }
};

uint64_t clean_hash(host::Size size) {
  host::Session clean(host::Model::load("builtin:sphere"), size, host::default_view);
  clean.render_background(2);
  return host::frame_hash(clean.canvas().framebuffer(), size.width, size.height);
}

// The whole loop, headless on the replay's clock, with a 2 s idle timeout: once the visitor's
// pen has been away that long the bundled demo draws (its ink appears, none of it journalled;
// the hint's card shows in the window over the frame and not in it),
// and the frame the pen comes near in, attract mode has stopped and the canvas is the clean
// object's, pixel for pixel; the visitor's second stroke is then the only ink.
void attract_mode_draws_while_idle_and_the_pen_stops_it(void**) {
  // The window's own pixels, overlays and all, are read back.
  SphereReplay k(write_return_visit(), 0, host::PresentPath::surface);
  auto& display = k.display;
  host::Session& session = k.session;
  host::PenConnection& pen = *k.pen;
  const host::Size size = SphereReplay::size;
  std::string error;
  const std::string journal_path = furrow_test::make_temp_dir("test-attract") + "/journal";
  const host::JournalScene scene{"builtin:sphere", size, host::default_view};
  std::unique_ptr<host::Journal> journal = host::Journal::open(journal_path, scene, error);
  assert_non_null(journal.get());
  pen.on_stroke_end([&journal](const Stroke& s) { journal->append_stroke(s); });
  host::AttractMode attract(session.canvas(), size, host::AttractSetup{});
  TurnProbe probe;
  probe.pen = &pen;
  probe.canvas = &session.canvas();
  probe.display = display.get();
  host::KioskLoopOptions o;
  o.exit_when_done = true;
  o.threads = 2;
  o.idle_timeout_us = 2 * second;
  o.attract = &attract;
  o.observer = &probe;
  host::KioskLoop loop(*display, session, pen, o);
  probe.loop = &loop;
  assert_true(loop.show_background());
  loop.run();
  loop.finish();
  journal->flush();

  print_message("attract: %d turns, %d inked pixels at most, %llu strokes\n", probe.turns_attracting, probe.most_ink_attracting, (unsigned long long)attract.strokes());
  assert_true(probe.turns_attracting > 60);
  // The card is on the screen over the frame, never in it; the rest of the window is the frame.
  assert_true(probe.card_differs > 1000);
  assert_int_equal(probe.elsewhere_differs, 0);
  assert_true(probe.most_ink_attracting > 50);
  assert_true(attract.strokes() > 0);
  assert_true(probe.arrived);
  assert_false(probe.attracting_at_arrival);
  assert_int_equal(probe.hash_at_arrival, clean_hash(size));
  const Canvas& c = session.canvas();
  assert_true(inked_in_rows(c, 63, 80) > 0);
  assert_int_equal(inked_in_rows(c, 0, 63) + inked_in_rows(c, 80, 120), 0);
  // The journal holds the visitor's two strokes, none of the demo's.
  journal.reset();
  journal = host::Journal::open(journal_path, scene, error);
  assert_non_null(journal.get());
  assert_int_equal(journal->actions_read(), 2);
}

// The final frame's hash of a headless kiosk replaying `path` with a 2 s idle timeout, with
// attract mode (the bundled demo, then a gosper painted) or without.
uint64_t final_hash(const std::string& path, bool attracting, uint64_t& attract_strokes) {
  SphereReplay k(path);
  auto& display = k.display;
  host::Session& session = k.session;
  host::PenConnection& pen = *k.pen;
  const host::Size size = SphereReplay::size;
  const host::Motif gosper = host::load_motif("gosper", false);
  HatchParams params;
  params.count = 3;
  host::AttractMode attract(session.canvas(), size,
                            host::attract_setup({}, &gosper, &params, session.model(), session.camera()));
  host::KioskLoopOptions o;
  o.exit_when_done = true;
  o.threads = 2;
  o.idle_timeout_us = 2 * second;
  if (attracting) o.attract = &attract;
  host::KioskLoop loop(*display, session, pen, o);
  assert_true(loop.show_background());
  loop.run();
  loop.finish();
  attract_strokes = attract.strokes();
  return host::frame_hash(session.canvas().framebuffer(), size.width, size.height);
}

// The pen comes back touching down at once (its proximity and its first points in one read):
// attract mode stops before the stroke draws, so the final frame is the one a kiosk without
// attract mode draws, pixel for pixel (the demo's and the motif's ink gone, the stroke whole).
void a_stroke_begun_as_the_pen_comes_leaves_no_trace_of_attract_mode(void**) {
  setenv("SDL_VIDEODRIVER", "dummy", 1);
  const std::string path = write_visits(5, true);
  uint64_t strokes = 0;
  const uint64_t with = final_hash(path, true, strokes);
  assert_true(strokes > 0);
  const uint64_t without = final_hash(path, false, strokes);
  assert_int_equal(with, without);
}

// One stroke at row `y` of a 160x120 screen, 0.2 s long, the pen then leaving.
void write_one_stroke(const std::string& path, int y) {
  FILE* f = start_recording(path);
  for (int i = 0; i <= 40; ++i) std::fprintf(f, "%d %d %d 700 0 0 p rd\n", i * 5000, 600 + 10 * i, y * 10);
  std::fprintf(f, "205000 0 0 0 0 0 - -\n");
  std::fclose(f);
}

// Attract mode's rounds, on a virtual clock a frame at a time: the folder's recordings in turn by
// name (the first's stroke at row 56, the second's at row 68), each followed by the motif
// painted over it, the picture held attract_hold_us, then cleared before the next round.
void attract_mode_plays_the_folder_in_turn_then_paints_holds_and_clears(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-attract-rounds");
  write_one_stroke(dir + "/1-upper.fpen", 56);
  write_one_stroke(dir + "/2-lower.fpen", 68);
  const host::Size size{160, 120};
  host::Session session(host::Model::load("builtin:sphere"), size, host::default_view);
  session.render_background(2);
  const Canvas& c = session.canvas();
  const host::Motif gosper = host::load_motif("gosper", false);
  HatchParams params;
  params.count = 2;
  host::AttractMode attract(session.canvas(), size,
                            host::attract_setup(host::checked_attract_recordings(dir), &gosper, &params,
                                                session.model(), session.camera()));
  const int64_t frame = second / 60;
  int64_t now = 0;
  attract.start(now);
  // Playing, then painting: each turn until the hold begins.
  int upper = -1, lower = -1, painting_turns = 0, ink_after_playing = -1;
  for (;;) {
    if (attract.painting()) {
      if (ink_after_playing < 0) {
        ink_after_playing = inked_in_rows(c, 0, size.height);
        upper = inked_in_rows(c, 50, 62);
        lower = inked_in_rows(c, 63, 80);
      }
      ++painting_turns;
    } else if (painting_turns > 0) {
      break;  // holding
    }
    attract.turn(now += frame);
    assert_true(now < 60 * second);
  }
  assert_true(upper > 0);
  assert_int_equal(lower, 0);
  assert_true(inked_in_rows(c, 0, size.height) > ink_after_playing);  // the motif's ink over the recording's
  assert_int_equal(attract.rounds(), 1);
  // Held: nothing changes until attract_hold_us has passed, then the ink goes and round two
  // plays the second recording.
  const int held = inked_in_rows(c, 0, size.height);
  const int64_t hold_end = attract.next_due_us();
  assert_true(hold_end - now <= host::attract_hold_us);
  while (now + frame < hold_end) {
    assert_false(attract.turn(now += frame));
    assert_int_equal(inked_in_rows(c, 0, size.height), held);
  }
  assert_true(attract.turn(now = hold_end));
  assert_int_equal(attract.rounds(), 2);
  assert_int_equal(inked_in_rows(c, 0, size.height), 0);
  for (int i = 0; i < 8; ++i) attract.turn(now += frame);  // the stroke under way, no motif yet
  assert_false(attract.painting());
  assert_int_equal(inked_in_rows(c, 50, 62), 0);
  assert_true(inked_in_rows(c, 63, 80) > 0);
  assert_int_equal(attract.strokes(), 2);
  attract.stop();
  assert_false(attract.active());

  // One round a start (a headless replay's): after its hold it rests, drawing nothing and due
  // nowhere, so the simulated clock skips to the pen's next sample.
  host::AttractSetup once = host::attract_setup(host::checked_attract_recordings(dir), nullptr, nullptr, session.model(),
                                                session.camera());
  once.motifs.clear();
  once.hatch.clear();
  once.rounds_per_start = 1;
  host::AttractMode one(session.canvas(), size, std::move(once));
  session.canvas().clear_ink();
  one.start(now);
  while (one.next_due_us() >= 0 && now < 120 * second) one.turn(now = std::max(now + frame, one.next_due_us()));
  assert_true(one.active());
  assert_int_equal(one.rounds(), 1);
  assert_int_equal(inked_in_rows(c, 0, size.height), 0);
  assert_false(one.turn(now += 3600 * second));
  assert_true(now < 3700 * second);
  furrow_test::remove_tree(dir);
}

// The attract folder is named with the file and line when it is relative, missing or holds no
// recording; a recording in it that is broken is named with its own file and line.
void a_bad_attract_folder_is_named_with_file_and_line(void**) {
  namespace settings = hal::settings;
  const std::string dir = furrow_test::make_temp_dir("test-attract-folder");
  const std::string empty = dir + "/empty", good = dir + "/good";
  assert_int_equal(mkdir(empty.c_str(), 0755), 0);
  assert_int_equal(mkdir(good.c_str(), 0755), 0);
  const struct {
    std::string value, expected;
  } bad[] = {
      {"attract", "k.conf:3: attract-folder: expected an absolute folder path, not 'attract'"},
      {dir + "/missing", "k.conf:3: attract-folder: " + dir + "/missing: cannot read the folder: No such file or directory"},
      {empty, "k.conf:3: attract-folder: " + empty + ": no .fpen recordings in the folder"},
  };
  for (const auto& b : bad) {
    settings::PenSettings pen;
    settings::KioskSettings kiosk;
    std::string e;
    assert_false(settings::parse_text("[kiosk]\n\nattract-folder = " + b.value + "\n", "k.conf", pen, kiosk, e));
    assert_string_equal(e.c_str(), b.expected.c_str());
  }
  furrow_test::write_text(good + "/b.fpen", std::string(host::embedded_demo_text()));
  furrow_test::write_text(good + "/a.fpen", "furrow-pen 1\ndevice x\nx 0 100 1\ny 0 100 1\npressure 0 1 0\nsamples\n0 1 2\n");
  furrow_test::write_text(good + "/notes.txt", "not a recording");
  settings::PenSettings pen;
  settings::KioskSettings kiosk;
  std::string e;
  assert_true(settings::parse_text("[kiosk]\nattract-folder = " + good + "\n", "k.conf", pen, kiosk, e));
  assert_string_equal(kiosk.attract_folder.value_or("").c_str(), good.c_str());
  std::vector<std::string> found;
  assert_true(settings::attract_recordings(good, found, e));
  assert_int_equal(found.size(), 2);
  assert_string_equal(found[0].c_str(), (good + "/a.fpen").c_str());
  try {
    host::checked_attract_recordings(good);
    fail_msg("a broken recording was taken");
  } catch (const host::CommandError& err) {
    const std::string m = err.what();
    if (m.rfind(good + "/a.fpen:", 0) != 0) fail_msg("%s", m.c_str());
  }
}

// A headless display and a kiosk loop on the sphere, nothing to replay.
struct HeadlessKiosk {
  static constexpr host::Size size{320, 240};
  std::unique_ptr<host::Display> display;
  host::Session session{host::Model::load("builtin:sphere"), size, host::default_view};
  std::unique_ptr<host::PenConnection> pen;
  std::unique_ptr<host::KioskLoop> loop;
  HeadlessKiosk() {
    setenv("SDL_VIDEODRIVER", "dummy", 1);
    host::DisplayOptions d;
    d.fullscreen = false;
    d.window_width = size.width;
    d.window_height = size.height;
    std::string error;
    display = host::Display::open(d, error);
    assert_non_null(display.get());
    assert_true(display->create_frame(size.width, size.height, error));
    hal::Recording none;
    none.info.name = "no pen";
    none.info.x = {0, 3199, 10};
    none.info.y = {0, 2399, 10};
    none.info.pressure = {0, 1000, 0};
    pen = std::make_unique<host::PenConnection>(hal::make_replay_source(none, hal::ReplayPace::fast), size);
    host::KioskLoopOptions o;
    o.threads = 2;
    o.exit_when_done = true;
    loop = std::make_unique<host::KioskLoop>(*display, session, *pen, o);
    assert_true(loop->show_background());
  }
  // 40 meanders with their default look painted over the sphere (`motif` must outlive the loop).
  void start_meanders(const host::Motif& motif) {
    host::HatchOptionText text;
    text.motif = "meander";
    HatchParams params = host::resolve_hatch_params(host::with_motif_look(text), session.model());
    params.count = 40;
    loop->start_hatching(motif, params);
  }
};

// A drag moves the view at once but renders only in the loop's turn: a coarse frame while the
// pen moves, the full view once it has rested 100 ms with the tip down, and nothing more on a
// release where it rested.
void a_resting_pen_refines_the_turned_view(void**) {
  HeadlessKiosk k;
  auto& turn = static_cast<host::KioskTurn&>(k.loop->turner());
  const vec3 eye_before = k.session.canvas().camera().eye();
  const int64_t ms = 1000;
  turn.turn_begin(100, 10);
  turn.frame(0);
  assert_int_equal(turn.full_views(), 0);  // not moved: nothing to show
  turn.turn_drag(140, 10);
  turn.frame(10 * ms);  // the coarse frame
  assert_int_equal(turn.full_views(), 0);
  turn.turn_drag(160, 10);
  turn.frame(30 * ms);
  turn.frame(129 * ms);  // resting 99 ms
  assert_int_equal(turn.full_views(), 0);
  turn.frame(130 * ms);  // resting 100 ms: the full view, the tip still down
  assert_int_equal(turn.full_views(), 1);
  assert_true(turn.turning());
  turn.frame(300 * ms);
  assert_int_equal(turn.full_views(), 1);
  turn.turn_end(160, 10);
  assert_int_equal(turn.full_views(), 1);  // rested where it was released: shown already
  assert_true(turn.view() == OrbitDrag::turned(host::default_view, HeadlessKiosk::size.width, 60, 0));
  const vec3 eye = k.session.canvas().camera().eye();
  assert_true(eye.x != eye_before.x || eye.z != eye_before.z);
}

// Hatching painted over the object is laid again, from its skeleton, on a view turned a
// quarter round: ink on the visible surface, every facing skeleton point at the surface's depth.
void hatching_is_laid_again_on_a_turned_view(void**) {
  HeadlessKiosk k;
  const host::Motif motif = host::load_motif("meander", false);
  k.start_meanders(motif);
  k.loop->run();  // the recording is empty: until the hatching is painted
  const Canvas& c = k.session.canvas();
  const int before = inked_pixels(c);
  assert_true(before > 500);
  size_t points = 0;
  for (const Stroke& piece : k.loop->hatch_skeleton()) points += piece.points.size();
  assert_true(points > 100);
  assert_true(k.loop->hatch_skeleton().size() > 1);

  host::Turner& turn = k.loop->turner();
  turn.turn_begin(100, 10);
  turn.turn_drag(100 - W / 4, 10);
  turn.turn_end(100 - W / 4, 10);
  const int after = inked_pixels(c);
  assert_true(after > before / 4);
  const Camera& cam = c.camera();
  int facing = 0;
  for (const Stroke& piece : k.loop->hatch_skeleton()) {
    for (const StrokePoint& p : piece.points) {
      if (dot(p.normal, normalize(cam.eye() - p.point)) <= fx::ratio(1, 2)) continue;
      const Projected q = cam.project(p.point);
      const int x = q.x.to_int_floor(), y = q.y.to_int_floor();
      if (x < 0 || x >= W || y < 0 || y >= H) continue;
      const fx surface = c.surface_depth(x, y);
      assert_int_not_equal(surface.raw, depth_none);
      assert_true(std::fabs(d(q.depth) - d(surface)) < 2 * d(cam.pixel_size_at(q.depth)));
      ++facing;
    }
  }
  assert_true(facing > 100);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      if (c.ink().at(x, y) != 0) assert_int_not_equal(c.surface_depth(x, y).raw, depth_none);
}

// Undo over the hatching: only the hatching's pieces that reach the undone stroke's region are
// laid again, and the picture is exactly the one before the stroke.
void undo_over_the_hatching_lays_again_only_its_region(void**) {
  HeadlessKiosk k;
  const host::Motif motif = host::load_motif("meander", false);
  k.start_meanders(motif);
  k.loop->run();
  Canvas& c = k.session.canvas();
  const uint64_t hatched = host::frame_hash(c.framebuffer(), W, H);
  host::History history;
  history.set_underlay(&k.loop->hatch_skeleton());
  history.add_stroke(front_stroke(c));
  assert_true(host::frame_hash(c.framebuffer(), W, H) != hatched);
  assert_true(history.undo(c));
  assert_true(host::frame_hash(c.framebuffer(), W, H) == hatched);
  const size_t pieces = k.loop->hatch_skeleton().size();
  assert_true(history.relaid() > 0);
  assert_true(history.relaid() < pieces);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(a_drag_turns_the_view_and_pitch_is_held),
      cmocka_unit_test(turning_keeps_the_strokes_on_the_surface),
      cmocka_unit_test(idle_reset_fires_after_the_timeout_and_not_before),
      cmocka_unit_test(the_pen_coming_near_stops_attract_mode_in_one_frame),
      cmocka_unit_test(the_loop_resets_after_the_idle_timeout_and_not_before),
      cmocka_unit_test(attract_mode_draws_while_idle_and_the_pen_stops_it),
      cmocka_unit_test(a_stroke_begun_as_the_pen_comes_leaves_no_trace_of_attract_mode),
      cmocka_unit_test(attract_mode_plays_the_folder_in_turn_then_paints_holds_and_clears),
      cmocka_unit_test(a_bad_attract_folder_is_named_with_file_and_line),
      cmocka_unit_test(a_resting_pen_refines_the_turned_view),
      cmocka_unit_test(hatching_is_laid_again_on_a_turned_view),
      cmocka_unit_test(undo_over_the_hatching_lays_again_only_its_region),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
