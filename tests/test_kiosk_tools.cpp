// The visitor's tools, driven by recordings written here the way the demo-recording tool
// writes them (a scripted pen: hovers, taps on the tool strip's targets, strokes, pauses) and
// replayed through the gestures onto a real model: a palette tap changes the colour of later
// ink; undo gives exactly the picture of a replay that never drew the stroke, redo gives it
// back, and only the stroke's region is handed to the display; clear asks for a second tap;
// the strip's targets are at least 8 mm on every screen from 1280x800 to 3840x2160; undo with
// many strokes lays again only those reaching into its region; a drag that starts on the
// background turns the object, one that starts on it draws.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "hal/replay/replay.hpp"
#include "host/display/display.hpp"
#include "host/frame_hash.hpp"
#include "host/hatch_options.hpp"
#include "host/kiosk/kiosk_loop.hpp"
#include "host/kiosk/stamps.hpp"
#include "host/kiosk/tools.hpp"
#include "host/session.hpp"
#include "host/stroke_feeder.hpp"
#include "tests/support/pen_script.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

#include "tests/support/display_frames.hpp"

using namespace furrow;
using namespace furrow::host;

namespace {

constexpr Size size{640, 400};

uint64_t hash_of(const Canvas& c) { return frame_hash(c.framebuffer(), c.width(), c.height()); }

using Script = furrow_test::PenScript;

ToolsSetup test_setup() {
  ToolsSetup s;
  s.strip.dpi = 96;
  return s;
}

// A kiosk without its window: the session, the tools and a feeder with their hooks.
struct Kiosk {
  Session session{Model::load("builtin:sphere"), size, default_view};
  VisitorTools tools{session.canvas(), size, test_setup()};
  StampPainter stamps{session.canvas(), session.model(), tools};
  Kiosk() { session.render_background(2); }
  explicit Kiosk(const ToolsSetup& setup) : tools{session.canvas(), size, setup} { session.render_background(2); }
  const Rect& button(ToolKind kind, int index = 0) const { return tools.strip().find(ToolId{kind, index})->rect; }
  void play(const Script& script) {
    FeederOptions o;
    o.hooks = tools.feeder_hooks();
    StrokeFeeder feeder(hal::make_replay_source(script.recording(), hal::ReplayPace::fast), size, o);
    feeder.play_to_end(session.canvas());
  }
  uint64_t hash() const { return hash_of(session.canvas()); }
};

void first_stroke(Script& s) { s.line(230, 170, 410, 190); }
void second_stroke(Script& s) { s.line(260, 260, 380, 140); }

// Ink pixels (at least half covered) nearer `rgb` than `other` in colour, and those nearer `other`.
int distance(Rgba a, Rgba b) {
  int d = 0;
  for (int s = 0; s < 24; s += 8) d += std::abs(int((a >> s) & 0xff) - int((b >> s) & 0xff));
  return d;
}
int ink_pixels_of(const Canvas& c, Rgba rgb, Rgba other_rgb, int& other) {
  int n = 0;
  other = 0;
  const Rgba* p = c.ink().pixels();
  for (int i = 0; i < c.width() * c.height(); ++i) {
    if ((p[i] >> 24) < 128) continue;
    if (distance(p[i], rgb) < distance(p[i], other_rgb)) ++n;
    else ++other;
  }
  return n;
}

void palette_tap_changes_later_ink(void**) {
  Kiosk k;
  const Rgba indigo = k.tools.strip().palette()[2], graphite = k.tools.strip().palette()[0];
  Script first;
  first_stroke(first);
  k.play(first);
  int other = 0;
  const int before = ink_pixels_of(k.session.canvas(), graphite, indigo, other);
  assert_true(before > 100);
  assert_int_equal(other, 0);

  Script pick;
  pick.tap(k.button(ToolKind::color, 2));
  second_stroke(pick);
  k.play(pick);
  const int blue = ink_pixels_of(k.session.canvas(), indigo, graphite, other);
  assert_true(other >= before * 9 / 10);  // the first stroke kept its colour
  assert_true(blue > 100);
  assert_int_equal(k.tools.state().color, 2);
  // The tap on the strip laid no ink of its own: the strip's pixels hold none.
  const Rect strip = k.tools.strip().area();
  const Rgba* ink = k.session.canvas().ink().pixels();
  for (int y = strip.y0; y < strip.y1; ++y)
    for (int x = strip.x0; x < strip.x1; ++x) assert_int_equal(ink[y * size.width + x] >> 24, 0);
}

void undo_is_the_replay_that_never_drew(void**) {
  Kiosk only_first;
  Script a;
  first_stroke(a);
  only_first.play(a);

  Kiosk both;
  Script b;
  first_stroke(b);
  second_stroke(b);
  both.play(b);
  const uint64_t with_both = both.hash();
  assert_true(with_both != only_first.hash());
  assert_int_equal(both.tools.history().entries(), 2);

  Kiosk undone;
  Script c;
  first_stroke(c);
  second_stroke(c);
  c.tap(undone.button(ToolKind::undo));
  undone.play(c);
  assert_true(undone.hash() == only_first.hash());
  assert_true(undone.tools.history().can_redo());

  Script d;
  d.tap(undone.button(ToolKind::redo));
  undone.play(d);
  assert_true(undone.hash() == with_both);
  assert_false(undone.tools.history().can_redo());
}

// Undo hands the display the stroke's region, not the frame.
void undo_uploads_only_the_stroke(void**) {
  Kiosk k;
  Script s;
  first_stroke(s);
  second_stroke(s);
  k.play(s);
  Canvas& canvas = k.session.canvas();
  canvas.dirty().clear();
  assert_true(k.tools.history().undo(canvas));
  int64_t dirty = 0;
  for (const Rect& r : canvas.dirty()) dirty += r.area();
  assert_true(dirty > 0);
  assert_true(dirty < int64_t(size.width) * size.height / 4);
}

void barrel_button_undoes(void**) {
  Kiosk only_first;
  Script a;
  first_stroke(a);
  only_first.play(a);

  Kiosk k;
  Script s;
  first_stroke(s);
  second_stroke(s);
  s.barrel();
  k.play(s);
  assert_true(k.hash() == only_first.hash());
}

void clear_asks_for_a_second_tap(void**) {
  Kiosk blank;
  Kiosk k;
  Script s;
  first_stroke(s);
  second_stroke(s);
  k.play(s);
  const uint64_t drawn = k.hash();

  Script once;
  once.tap(k.button(ToolKind::clear));
  k.play(once);
  assert_true(k.hash() == drawn);
  assert_true(k.tools.state().clear_armed);

  // A stroke in between disarms it: the next tap asks again.
  Script between;
  between.line(300, 120, 340, 120);
  between.tap(k.button(ToolKind::clear));
  k.play(between);
  assert_true(k.hash() != blank.hash());
  assert_true(k.tools.state().clear_armed);

  Script twice;
  twice.tap(k.button(ToolKind::clear));
  k.play(twice);
  assert_false(k.tools.state().clear_armed);
  assert_true(k.hash() == blank.hash());

  // Undo brings the drawing back.
  Script undo;
  undo.tap(k.button(ToolKind::undo));
  k.play(undo);
  assert_true(k.hash() != blank.hash());
  assert_true(k.hash() != drawn);  // with the short stroke
  Script again;
  again.tap(k.button(ToolKind::undo));
  k.play(again);
  assert_true(k.hash() == drawn);
}

// Every target at least 8 mm, on the screen, apart, inside the strip; the side follows the hand.
void strip_fits_every_screen(void**) {
  const Size screens[] = {{1280, 800}, {1920, 1080}, {2560, 1440}, {3840, 2160}, {800, 1280}, {1080, 1920}, {2160, 3840}};
  const double dpis[] = {fallback_dpi, 96, 141, 185, 280};
  for (const Size& s : screens)
    for (double dpi : dpis)
      for (bool left : {false, true}) {
        StripSpec spec;
        spec.dpi = dpi;
        spec.left_handed = left;
        const ToolStrip strip(s, spec);
        const double px_per_mm = dpi / 25.4;
        const Rect a = strip.area();
        assert_true(a.x0 >= 0 && a.y0 >= 0 && a.x1 <= s.width && a.y1 <= s.height);
        if (s.width > s.height) assert_true(left ? a.x0 == 0 : a.x1 == s.width);
        else assert_true(a.y1 == s.height);
        assert_int_equal(strip.buttons().size(), 5 + 3 + 5 + 6 + 5);
        for (size_t i = 0; i < strip.buttons().size(); ++i) {
          const Rect& r = strip.buttons()[i].rect;
          assert_true(r.x1 - r.x0 >= min_target_mm * px_per_mm && r.y1 - r.y0 >= min_target_mm * px_per_mm);
          assert_true(r.x0 >= a.x0 && r.y0 >= a.y0 && r.x1 <= a.x1 && r.y1 <= a.y1);
          for (size_t j = 0; j < i; ++j) assert_true(rect_intersection(r, strip.buttons()[j].rect).empty());
          const fx cx = fx::from_int((r.x0 + r.x1) / 2), cy = fx::from_int((r.y0 + r.y1) / 2);
          assert_true(strip.hit(cx, cy) == strip.buttons()[i].id);
        }
      }
}

// The selected tool is marked: its button's pixels change when it is picked.
void selection_is_visible(void**) {
  StripSpec spec;
  spec.dpi = 96;
  const ToolStrip strip({1920, 1080}, spec);
  StripState plain, picked;
  picked.color = 3;
  std::vector<uint32_t> a, b;
  strip.paint(plain, a);
  strip.paint(picked, b);
  const Rect r = strip.find(ToolId{ToolKind::color, 3})->rect, area = strip.area();
  int changed = 0;
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const size_t i = size_t(y - area.y0) * size_t(area.x1 - area.x0) + size_t(x - area.x0);
      changed += a[i] != b[i];
    }
  assert_true(changed > (r.x1 - r.x0) * 2);
}

// A stamp grows where it was tapped: its first skeleton point is the tapped surface point, within
// a pixel on the screen; it grows a frame's budget at a time; a stroke finishes it at once;
// undo takes it away exactly.
void stamp_grows_at_the_tap(void**) {
  Kiosk k;
  const uint64_t blank = k.hash();
  Script s;
  s.tap(k.button(ToolKind::width, 2));
  s.tap(k.button(ToolKind::stamp, 3));  // gosper
  s.tap(300, 180);
  k.play(s);
  assert_true(k.tools.state().stamp == 3);
  assert_true(k.stamps.growing());
  // Progressive: a budget smaller than the stamp (it takes about 700 sub-steps here, a fifth of
  // a kiosk frame's budget) leaves it growing.
  assert_true(k.stamps.grow(200));
  assert_true(k.stamps.growing());
  // The stamp keeps its own skeleton; the canvas keeps none of it.
  assert_int_equal(k.session.canvas().skeleton_size(), 0);
  vec3 tapped, normal;
  assert_true(k.session.canvas().pick(fx::ratio(601, 2), fx::ratio(361, 2), tapped, normal));
  const std::vector<StrokePoint>& grown = k.stamps.growing_skeleton().points;
  assert_true(grown.size() > 10);
  const Projected p = k.session.camera().project(grown.front().point), q = k.session.camera().project(tapped);
  assert_true(std::fabs(double(p.x) - double(q.x)) <= 1 && std::fabs(double(p.y) - double(q.y)) <= 1);
  assert_true(std::fabs(double(p.x) - 300.5) <= 1 && std::fabs(double(p.y) - 180.5) <= 1);
  const size_t after_one = grown.size();
  const vec3 first_point = grown.front().point;

  // A stroke (with a brush picked again) finishes it at once, before the stroke is drawn.
  Script stroke;
  stroke.tap(k.button(ToolKind::brush, 0));
  stroke.line(250, 280, 390, 280);
  k.play(stroke);
  assert_false(k.stamps.growing());
  assert_int_equal(k.tools.history().entries(), 2);
  const std::vector<const Stroke*> kept = k.tools.history().in_force();
  assert_true(kept[0]->points.size() > after_one);
  assert_true(kept[0]->points.front().point == first_point);

  Script undo;
  undo.tap(k.button(ToolKind::undo));
  undo.tap(k.button(ToolKind::undo));
  k.play(undo);
  assert_true(k.hash() == blank);
}

// The visitor's drawing is held within its memory bound: past it a stroke or a stamp draws
// nothing, the strip calls for undo and clear, and an undo makes room again (what only redo
// could bring back goes first).
void the_drawing_stays_within_its_memory_bound(void**) {
  const auto stroke_at = [](Script& s, int dy) { s.line(230, 150 + dy, 410, 170 + dy); };
  size_t one = 0;
  {
    Kiosk probe;
    Script s;
    stroke_at(s, 0);
    probe.play(s);
    one = probe.tools.visit().bytes();
  }
  assert_true(one > 1000);
  ToolsSetup setup = test_setup();
  setup.drawing_budget_bytes = one * 5 / 2;
  Kiosk k(setup);
  Script three;
  for (int i = 0; i < 3; ++i) stroke_at(three, 30 * i);
  k.play(three);
  assert_int_equal(k.tools.history().entries(), 3);
  assert_false(k.tools.state().drawing_full);
  const uint64_t drawn = k.hash();
  std::vector<uint32_t> open_strip;
  k.tools.strip().paint(k.tools.state(), open_strip);

  Script more;
  stroke_at(more, 90);
  more.tap(k.button(ToolKind::stamp, 1));
  more.tap(320, 200);
  k.play(more);
  k.stamps.finish_growing();
  assert_true(k.hash() == drawn);
  assert_int_equal(k.tools.history().entries(), 3);
  assert_true(k.tools.state().drawing_full);
  assert_true(k.tools.visit().bytes() < setup.drawing_budget_bytes + one);
  std::vector<uint32_t> full_strip;
  k.tools.strip().paint(k.tools.state(), full_strip);
  const Rect undo = k.button(ToolKind::undo), area = k.tools.strip().area();
  const size_t at = size_t((undo.y0 + undo.y1) / 2 - area.y0) * size_t(area.x1 - area.x0) + size_t(undo.x0 + 3 - area.x0);
  assert_true(full_strip[at] != open_strip[at]);

  // Undo makes room; the next stroke takes the undone one's place.
  Script undo_then_draw;
  undo_then_draw.tap(k.button(ToolKind::undo));
  undo_then_draw.tap(k.button(ToolKind::brush, 0));
  k.play(undo_then_draw);
  assert_false(k.tools.state().drawing_full);
  Script again;
  stroke_at(again, 90);
  k.play(again);
  assert_int_equal(k.tools.history().entries(), 3);
  assert_false(k.tools.history().can_redo());
  assert_true(k.hash() != drawn);
  assert_true(k.tools.visit().bytes() < setup.drawing_budget_bytes + one);
}

// The stamp is laid again from its skeleton with the same pixels: undo then redo of a later
// stroke leaves the stamped picture as it was drawn live.
void stamp_lays_again_exactly(void**) {
  Kiosk k;
  Script s;
  s.tap(k.button(ToolKind::stamp, 1));  // dragon
  s.tap(320, 200);
  k.play(s);
  k.stamps.finish_growing();
  const uint64_t stamped = k.hash();
  assert_true(k.tools.history().can_undo());
  Script undo_redo;
  undo_redo.tap(k.button(ToolKind::undo));
  undo_redo.tap(k.button(ToolKind::redo));
  k.play(undo_redo);
  assert_true(k.hash() == stamped);
}

// With the turn tool picked, drags turn the object and draw nothing; picked again, pen draws.
struct RecordedTurn final : TurnTarget {
  int begins = 0, drags = 0, ends = 0, last_x = 0;
  void turn_begin(int, int) override { ++begins; }
  void turn_drag(int x, int) override {
    ++drags;
    last_x = x;
  }
  ViewAngles turn_end(int, int) override {
    ++ends;
    return default_view;
  }
  bool turning() const override { return begins > ends; }
};

void turn_tool_drags_turn(void**) {
  Kiosk k;
  const uint64_t blank = k.hash();
  RecordedTurn turn;
  k.tools.set_turn_target(&turn);
  Script s;
  s.tap(k.button(ToolKind::turn));
  first_stroke(s);
  k.play(s);
  assert_true(k.tools.turning());
  assert_int_equal(turn.begins, 1);
  assert_int_equal(turn.ends, 1);
  assert_true(turn.drags > 20);
  assert_true(std::abs(turn.last_x - 410) <= 2);
  assert_true(k.hash() == blank);
  assert_int_equal(k.tools.history().entries(), 0);

  Script back;
  back.tap(k.button(ToolKind::turn));
  first_stroke(back);
  k.play(back);
  assert_false(k.tools.turning());
  assert_int_equal(turn.begins, 1);
  assert_int_equal(k.tools.history().in_force().size(), 1);
}

// Twelve short strokes spread over the sphere, then one across the top left whose region holds
// exactly two of them (crossed by it); the rest lie well beyond its reach.
void spread_strokes(Script& s) {
  for (int i = 0; i < 5; ++i) s.line(200 + 60 * i, 270, 225 + 60 * i, 270, 10);
  for (int i = 0; i < 5; ++i) s.line(200 + 60 * i, 330 - 100, 225 + 60 * i, 330 - 100, 10);
  s.line(225, 130, 225, 170, 10);  // crossed by the last stroke
  s.line(275, 130, 275, 170, 10);  // crossed by the last stroke
}
void crossing_stroke(Script& s) { s.line(200, 150, 300, 150, 20); }

// Undo with many strokes in force clears the last stroke's region and lays again only the two
// strokes reaching into it, with exactly the picture of a replay that never drew it; redo lays
// those and the stroke again and gives back the picture with it.
void undo_lays_again_only_the_strokes_in_its_region(void**) {
  Kiosk without;
  Script a;
  spread_strokes(a);
  without.play(a);
  assert_int_equal(without.tools.history().entries(), 12);

  Kiosk k;
  Script b;
  spread_strokes(b);
  crossing_stroke(b);
  k.play(b);
  const uint64_t with_all = k.hash();
  assert_int_equal(k.tools.history().entries(), 13);
  assert_true(with_all != without.hash());

  Script undo;
  undo.tap(k.button(ToolKind::undo));
  k.play(undo);
  assert_int_equal(k.tools.history().in_force().size(), 12);
  assert_int_equal(k.tools.history().relaid(), 2);
  assert_true(k.hash() == without.hash());

  Script redo;
  redo.tap(k.button(ToolKind::redo));
  k.play(redo);
  assert_int_equal(k.tools.history().relaid(), 3);  // the two and the stroke itself
  assert_true(k.hash() == with_all);
}

// The kiosk's turning on a display that shows nothing.
struct TurningKiosk : Kiosk {
  std::unique_ptr<Display> display;
  std::unique_ptr<KioskTurn> turn;
  TurningKiosk() {
    display = furrow_test::open_dummy_window(size.width, size.height);
    std::string error;
    assert_true(display->create_frame(size.width, size.height, error));
    turn = std::make_unique<KioskTurn>(session.canvas(), default_view, [this] { return tools.history().in_force(); }, *display, 2);
    tools.set_turn_target(turn.get());
  }
  bool background(int x, int y) const { return session.canvas().surface_depth(x, y).raw == depth_none; }
};

// Within two pixel sizes of the surface's depth at its pixel, for every point facing the eye
// by 60 degrees or less; returns how many were.
int facing_points_on_surface(const Canvas& c, const Stroke& s) {
  const Camera& cam = c.camera();
  int facing = 0;
  for (const StrokePoint& p : s.points) {
    if (dot(p.normal, normalize(cam.eye() - p.point)) <= fx::ratio(1, 2)) continue;
    const Projected q = cam.project(p.point);
    const int x = q.x.to_int_floor(), y = q.y.to_int_floor();
    assert_true(x >= 0 && x < c.width() && y >= 0 && y < c.height());
    const fx surface = c.surface_depth(x, y);
    assert_int_not_equal(surface.raw, depth_none);
    assert_true(std::abs(q.depth.raw - surface.raw) < 2 * cam.pixel_size_at(q.depth).raw);
    ++facing;
  }
  return facing;
}

// A drag that starts on the background (above the sphere) turns the object: the yaw follows
// the pen, nothing is drawn, the stroke already drawn is laid again on the turned view on the
// surface. A tap on the background changes nothing and renders nothing.
void a_drag_on_the_background_turns_the_object(void**) {
  TurningKiosk k;
  Script s;
  first_stroke(s);
  k.play(s);
  assert_true(k.background(320, 12));
  const uint64_t before = k.hash();

  Script tap;
  tap.tap(320, 12);
  k.play(tap);
  assert_int_equal(k.turn->full_views(), 0);
  assert_true(k.turn->view() == default_view);

  Script drag;
  drag.line(320, 12, 480, 12);
  k.play(drag);
  assert_int_equal(k.turn->full_views(), 1);
  assert_int_equal(k.tools.history().entries(), 1);
  // A quarter of the screen's width is 45 degrees (within the pen filter's pixel); the pen
  // moved right, the eye left.
  assert_true(std::abs(k.turn->view().yaw.raw - (default_view.yaw - fx::from_int(45)).raw) <= fx::from_int(1).raw);
  assert_int_equal(k.turn->view().pitch.raw, default_view.pitch.raw);
  assert_true(k.hash() != before);
  const Canvas& c = k.session.canvas();
  const Stroke& stroke = *k.tools.history().in_force()[0];
  assert_true(facing_points_on_surface(c, stroke) > int(stroke.points.size()) / 4);
  int inked = 0;
  for (int y = 0; y < c.height(); ++y)
    for (int x = 0; x < c.width(); ++x) {
      if (c.ink().at(x, y) == 0) continue;
      ++inked;
      assert_int_not_equal(c.surface_depth(x, y).raw, depth_none);  // ink only on the object
    }
  assert_true(inked > 100);
}

// With the turning on, a stroke that starts on the object draws and does not turn.
void a_drag_on_the_object_draws(void**) {
  TurningKiosk k;
  assert_false(k.background(230, 170));
  Script s;
  first_stroke(s);
  k.play(s);
  assert_int_equal(k.tools.history().entries(), 1);
  assert_int_equal(k.turn->full_views(), 0);
  assert_true(k.turn->view() == default_view);
}

// The whole kiosk loop on a headless display, a recording replayed on its simulated clock: a
// drag from the background moves, rests 200 ms with the tip down, then moves on and lifts. The
// loop shows coarse frames (once a frame, not once a pen sample), the full view once during the
// rest and once after the release; the stroke drawn before stays the only history entry.
void the_loop_turns_coarse_then_refines_at_rest_and_release(void**) {
  auto display = furrow_test::open_dummy_window(size.width, size.height);
  std::string error;
  assert_true(display->create_frame(size.width, size.height, error));
  Session session(Model::load("builtin:sphere"), size, default_view);
  VisitorTools tools(session.canvas(), size, test_setup());
  Script s;
  first_stroke(s);
  s.hover(320, 12);
  int samples = 0;
  for (int i = 0; i <= 20; ++i, ++samples) s.press(320 + 4 * i, 12);
  for (int i = 0; i < 40; ++i, ++samples) s.press(400, 12);
  for (int i = 1; i <= 20; ++i, ++samples) s.press(400 + 4 * i, 12);
  s.hover(480, 12);
  FeederOptions o;
  o.hooks = tools.feeder_hooks();
  PenConnection pen(hal::make_replay_source(s.recording(), hal::ReplayPace::realtime), size, o);
  KioskLoopOptions lo;
  lo.threads = 2;
  lo.exit_when_done = true;
  lo.tools = &tools;
  KioskLoop loop(*display, session, pen, lo);
  tools.set_turn_target(&loop.turner());
  assert_true(loop.show_background());
  loop.run();
  loop.finish();
  const auto& turn = static_cast<const KioskTurn&>(loop.turner());
  assert_int_equal(turn.full_views(), 2);
  assert_true(turn.coarse_frames() >= 4);
  assert_true(turn.coarse_frames() < samples / 2);
  assert_true(std::abs(turn.view().yaw.raw - (default_view.yaw - fx::from_int(45)).raw) <= fx::from_int(1).raw);
  assert_int_equal(tools.history().entries(), 1);
}

// The hatching's skeleton counts against the drawing's bound: with a bound smaller than the
// hatching the painting stops at it (its skeleton within an increment of the bound), and a
// visitor's stroke is then refused.
struct Hatched {
  size_t underlay = 0, skeleton = 0;
  int motifs = 0;
  bool finished = false;
  uint64_t refused = 0;
};
Hatched hatch_within(size_t budget) {
  auto display = furrow_test::open_dummy_window(size.width, size.height);
  std::string error;
  assert_true(display->create_frame(size.width, size.height, error));
  Session session(Model::load("builtin:sphere"), size, default_view, kiosk_canvas_limits());
  ToolsSetup setup = test_setup();
  setup.drawing_budget_bytes = budget;
  VisitorTools tools(session.canvas(), size, setup);
  hal::Recording none = Script{}.recording();
  PenConnection pen(hal::make_replay_source(none, hal::ReplayPace::fast), size);
  KioskLoopOptions lo;
  lo.threads = 2;
  lo.exit_when_done = true;
  lo.tools = &tools;
  KioskLoop loop(*display, session, pen, lo);
  assert_true(loop.show_background());
  const Motif motif = load_motif("meander", false);
  HatchOptionText text;
  text.motif = "meander";
  HatchParams params = resolve_hatch_params(with_motif_look(text), session.model());
  params.count = 40;
  loop.start_hatching(motif, params);
  loop.run();
  Hatched h;
  h.underlay = tools.visit().underlay_bytes();
  for (const Stroke& piece : loop.hatch_skeleton()) h.skeleton += History::stroke_bytes(piece);
  h.motifs = loop.painter()->progress().motifs_done;
  h.finished = loop.painter()->finished();
  Script stroke;
  first_stroke(stroke);
  FeederOptions o;
  o.hooks = tools.feeder_hooks();
  StrokeFeeder feeder(hal::make_replay_source(stroke.recording(), hal::ReplayPace::fast), size, o);
  feeder.play_to_end(session.canvas());
  h.refused = tools.refused();
  return h;
}

void the_hatching_stops_at_the_drawings_bound(void**) {
  const Hatched whole = hatch_within(visit_drawing_budget_bytes);
  assert_true(whole.finished && whole.motifs == 40);
  assert_int_equal(whole.underlay, whole.skeleton);
  assert_true(whole.underlay > 30000);
  assert_int_equal(whole.refused, 0);
  const size_t bound = whole.underlay / 3;
  const Hatched cut = hatch_within(bound);
  assert_true(cut.finished);
  assert_true(cut.motifs < whole.motifs);
  assert_int_equal(cut.underlay, cut.skeleton);
  // An increment is a frame's budget of turtle sub-steps, a skeleton point or so each.
  const size_t increment = size_t(HatchPainter::frame_budget) * 2 * sizeof(StrokePoint);
  print_message("hatching %zu bytes whole, %zu at a bound of %zu\n", whole.underlay, cut.underlay, bound);
  assert_true(cut.underlay >= bound && cut.underlay < bound + increment && cut.underlay < whole.underlay);
  assert_int_equal(cut.refused, 1);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(palette_tap_changes_later_ink), cmocka_unit_test(undo_is_the_replay_that_never_drew),
      cmocka_unit_test(undo_uploads_only_the_stroke),  cmocka_unit_test(barrel_button_undoes),
      cmocka_unit_test(clear_asks_for_a_second_tap),   cmocka_unit_test(strip_fits_every_screen),
      cmocka_unit_test(selection_is_visible),          cmocka_unit_test(stamp_grows_at_the_tap),
      cmocka_unit_test(stamp_lays_again_exactly),       cmocka_unit_test(turn_tool_drags_turn),
      cmocka_unit_test(undo_lays_again_only_the_strokes_in_its_region),
      cmocka_unit_test(the_drawing_stays_within_its_memory_bound),
      cmocka_unit_test(the_hatching_stops_at_the_drawings_bound),
      cmocka_unit_test(a_drag_on_the_background_turns_the_object),
      cmocka_unit_test(a_drag_on_the_object_draws),
      cmocka_unit_test(the_loop_turns_coarse_then_refines_at_rest_and_release),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
