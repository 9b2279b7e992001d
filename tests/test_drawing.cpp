// What the kiosk draws from a pen, end to end in process: the bundled demo through gestures and
// the turtle on the seashell; each finished stroke's skeleton lays the same pixels again on a
// fresh canvas (the drawing's truth), and on a turned view only what faces the eye; the brushes
// each change the picture and repeat exactly; the kiosk's --brush and filter options are checked
// as usage errors, and recording does not take the drawing options.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "host/brushes.hpp"
#include "host/frame_hash.hpp"
#include "host/recordings.hpp"
#include "host/session.hpp"
#include "host/stroke_feeder.hpp"
#include "tests/support/run.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow;
using namespace furrow::host;

namespace {

constexpr Size size{480, 300};
const std::string furrow_binary = std::string(FURROW_BINARY_DIR) + "/bin/furrow";

uint64_t hash_of(const Canvas& c) { return frame_hash(c.framebuffer(), c.width(), c.height()); }

struct Drawn {
  uint64_t hash = 0, background = 0;
  std::vector<Stroke> strokes;
  GestureCounts counts;
};

Drawn draw_demo(BrushKind kind, ViewAngles view = default_view, int max_stroke_points = FeederOptions{}.max_stroke_points) {
  Session session(Model::load("builtin:seashell"), size, view);
  session.render_background(2);
  Drawn d;
  d.background = hash_of(session.canvas());
  FeederOptions o;
  const BrushSetup b = make_brush(kind, session.model().field(), session.camera());
  o.brush = b.brush;
  o.spacing = b.spacing;
  o.max_stroke_points = max_stroke_points;
  StrokeFeeder feeder(open_embedded_demo(hal::ReplayOptions{hal::ReplayPace::fast}), size, o);
  feeder.play_to_end(session.canvas());
  d.hash = hash_of(session.canvas());
  d.strokes = feeder.finished_strokes();
  d.counts = feeder.counts();
  return d;
}

void the_demo_is_eleven_strokes_kept_as_skeletons(void**) {
  const Drawn d = draw_demo(BrushKind::plain);
  assert_int_equal(d.counts.strokes, 11);
  assert_int_equal(d.strokes.size(), 11);
  assert_int_equal(d.counts.taps, 0);
  assert_int_equal(d.counts.proximity_ins, 2);  // it leaves range once in the middle
  for (const Stroke& s : d.strokes) {
    assert_true(s.points.size() > 3);
    assert_true(s.points.front().starts);
    for (size_t i = 1; i < s.points.size(); ++i) assert_true(s.points[i].t_us >= s.points[i - 1].t_us);
  }
  assert_true(d.hash != d.background);
}

void skeletons_draw_the_same_picture_again(void**) {
  for (BrushKind kind : {BrushKind::plain, BrushKind::engraved, BrushKind::dashed, BrushKind::tone, BrushKind::tone_color}) {
    const Drawn live = draw_demo(kind);
    Session again(Model::load("builtin:seashell"), size, default_view);
    again.render_background(1);
    for (const Stroke& s : live.strokes) draw_stroke(again.canvas(), s);
    assert_true(hash_of(again.canvas()) == live.hash);
  }
}

// A stroke longer than its skeleton may hold goes on as a new stroke from where it reached:
// every piece is kept (laying them again gives the live picture), none holds more than the
// bound, and the pen's path is the same (the last point of each piece starts the next).
void a_long_stroke_goes_on_as_new_strokes_all_kept(void**) {
  const Drawn whole = draw_demo(BrushKind::plain);
  const int max_points = int(StrokeWalker::walk_margin_points) + 64;
  const Drawn split = draw_demo(BrushKind::plain, default_view, max_points);
  assert_true(split.counts.strokes > whole.counts.strokes + 5);
  assert_int_equal(split.strokes.size(), split.counts.strokes);
  size_t whole_points = 0, split_points = 0;
  for (const Stroke& s : whole.strokes) whole_points += s.points.size();
  for (const Stroke& s : split.strokes) {
    assert_true(s.points.size() <= size_t(max_points));
    split_points += s.points.size();
  }
  assert_true(split_points >= whole_points * 9 / 10);
  Session again(Model::load("builtin:seashell"), size, default_view);
  again.render_background(1);
  for (const Stroke& s : split.strokes) draw_stroke(again.canvas(), s);
  assert_true(hash_of(again.canvas()) == split.hash);
}

void brushes_differ_and_repeat(void**) {
  std::vector<uint64_t> hashes;
  for (BrushKind kind : {BrushKind::plain, BrushKind::engraved, BrushKind::dashed, BrushKind::tone, BrushKind::tone_color}) {
    const Drawn a = draw_demo(kind), b = draw_demo(kind);
    assert_true(a.hash == b.hash);
    for (uint64_t h : hashes) assert_true(h != a.hash);
    hashes.push_back(a.hash);
  }
}

// The object turned half round: the skeletons laid on that view ink only near their points
// that the turned eye sees (facing it, and not behind the surface the background shows there);
// the rest of each stroke, on the far side now, stays hidden.
void a_half_turn_shows_only_what_faces_the_eye(void**) {
  const Drawn front = draw_demo(BrushKind::plain);
  Session behind(Model::load("builtin:seashell"), size, ViewAngles{default_view.yaw + fx::from_int(180), default_view.pitch});
  behind.render_background(2);
  const Canvas& c = behind.canvas();
  const Camera& cam = behind.camera();
  struct Seen {
    double x, y;
  };
  std::vector<Seen> seen;
  size_t points = 0;
  for (const Stroke& s : front.strokes) {
    draw_stroke(behind.canvas(), s);
    for (const StrokePoint& p : s.points) {
      ++points;
      const Projected q = cam.project(p.point);
      const int x = q.x.to_int_floor(), y = q.y.to_int_floor();
      if (!q.in_front || x < 0 || y < 0 || x >= c.width() || y >= c.height()) continue;
      const fx surface = c.surface().depth_at(x, y);
      const bool facing = dot(p.normal, cam.eye() - p.point).raw > 0;
      const bool in_view = surface.raw != depth_none && q.depth <= surface + cam.pixel_size_at(surface) * 8;
      if (facing && in_view) seen.push_back({double(q.x), double(q.y)});
    }
  }
  int64_t inked = 0;
  for (int y = 0; y < c.height(); ++y)
    for (int x = 0; x < c.width(); ++x) {
      if (c.ink().at(x, y) == 0) continue;
      ++inked;
      double best = 1e9;
      for (const Seen& p : seen) best = std::min(best, std::hypot(p.x - (x + 0.5), p.y - (y + 0.5)));
      if (best > 4) fail_msg("ink at %d,%d, %.1f px from any point the turned eye sees", x, y, best);
    }
  print_message("%zu of %zu skeleton points seen from behind, %lld pixels inked\n", seen.size(), points, (long long)inked);
  assert_true(seen.size() < points / 4);
}

// The hover cursor's state: where the pen hovers, hidden while it draws and once it leaves; the
// eraser end says so.
void the_hover_state_follows_the_pen(void**) {
  hal::Recording r;
  r.info.name = "pen";
  r.info.x = {0, 4799, 10};
  r.info.y = {0, 2999, 10};
  r.info.pressure = {0, 100, 0};
  const auto sample = [](int64_t t, int32_t x, bool tip, bool in, hal::PenTool tool = hal::PenTool::pen) {
    hal::PenSample s;
    s.t_us = t;
    s.x = x;
    s.y = 1500;
    s.pressure = tip ? 50 : 0;
    s.tip_down = tip;
    s.in_proximity = in;
    s.tool = in ? tool : hal::PenTool::none;
    return s;
  };
  r.samples = {sample(0, 2000, false, true), sample(5000, 2100, false, true), sample(10000, 2200, true, true),
               sample(15000, 2205, true, true), sample(20000, 2400, false, true),
               sample(25000, 2500, false, true, hal::PenTool::eraser), sample(30000, 2500, false, false)};
  Session session(Model::load("builtin:sphere"), size, default_view);
  session.render_background(1);
  StrokeFeeder feeder(hal::make_replay_source(r, hal::ReplayPace::fast), size, FeederOptions{});
  std::vector<HoverState> seen;
  feeder.on_gesture([&](const gesture::GestureEvent&) { seen.push_back(feeder.hover()); });
  feeder.play_to_end(session.canvas());
  // proximity_in hover | hover | stroke_begin | stroke_point | stroke_end tap (10 ms, 0.5 mm)
  // hover | tool_change hover | proximity_out.
  assert_true(seen.size() >= 8);
  assert_true(seen[0].in_range && seen[1].in_range);
  assert_true(std::fabs(double(seen[1].x) - 2000.5 / 10) < 1);  // 4800 units on 480 pixels
  bool drew_hidden = false;
  for (const HoverState& h : seen) drew_hidden |= !h.in_range;
  assert_true(drew_hidden);
  assert_false(feeder.hover().in_range);
  bool eraser_seen = false;
  for (const HoverState& h : seen) eraser_seen |= h.in_range && h.eraser;
  assert_true(eraser_seen);
  assert_int_equal(feeder.counts().strokes, 1);
  assert_int_equal(feeder.counts().taps, 1);
}

void options_are_checked(void**) {
  struct Case {
    const char* args;
    const char* says;
  } cases[] = {
      {"kiosk --brush charcoal", "--brush: expected one of plain, engraved, dashed, tone, tone-color, got 'charcoal'"},
      {"kiosk --pen-filter 2", "--pen-filter: expected off or MIN_CUTOFF,BETA[,D_CUTOFF]"},
      {"kiosk --pressure-filter 1,2,3,4", "--pressure-filter: expected off or"},
  };
  for (const Case& c : cases) {
    const furrow_test::RunResult r = furrow_test::run_program(
        furrow_test::split_words(furrow_binary + " " + c.args + " --exit-when-done"), {{"SDL_VIDEODRIVER", "dummy"}});
    if (r.status != 2 || r.err.find(c.says) == std::string::npos || r.err.find('\n') != r.err.size() - 1)
      fail_msg("furrow %s: status %d, '%s'", c.args, r.status, r.err.c_str());
  }
  // Recording takes the samples' settings only.
  const furrow_test::RunResult r =
      furrow_test::run_program(furrow_test::split_words(furrow_binary + " record --pen-filter off --input x -o /dev/null"));
  assert_int_equal(r.status, 2);
  assert_non_null(std::strstr(r.err.c_str(), "pen-filter"));
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(the_demo_is_eleven_strokes_kept_as_skeletons),
      cmocka_unit_test(skeletons_draw_the_same_picture_again),
      cmocka_unit_test(a_long_stroke_goes_on_as_new_strokes_all_kept),
      cmocka_unit_test(brushes_differ_and_repeat),
      cmocka_unit_test(a_half_turn_shows_only_what_faces_the_eye),
      cmocka_unit_test(the_hover_state_follows_the_pen),
      cmocka_unit_test(options_are_checked),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
