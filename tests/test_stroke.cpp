// Brush strokes walked by the turtle (device/stroke): the skeleton lies on the surface, points
// come a spacing apart along it whatever the pen's speed, the walk grows with every pen point,
// the pen lifts off the object and across a depth step, draw_stroke lays a stroke again to the
// same pixels and hides what a turned view cannot see, and the brushes (noise, dashes, tone, the
// eraser) do what they say. Hatching's use of the same brush is held by test_hatch's goldens.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

#include "device/stroke/stroke.hpp"

using namespace furrow;

namespace {

constexpr int W = 320, H = 240;
const Sphere unit_sphere({fx{}, fx{}, fx{}}, fx::from_int(1));

double d(fx v) { return v.raw / 65536.0; }
fx px(double v) { return fx::from_raw(int32_t(std::lround(v * 65536))); }

std::unique_ptr<Canvas> make_canvas(const Field& field, int yaw = 20, int pitch = 15) {
  const Camera cam = Camera::framing(field.bounds(), fx::from_int(yaw), fx::from_int(pitch), W, H);
  auto c = std::make_unique<Canvas>(field, cam);
  c->render_background_rows(0, H);
  c->finish_background();
  c->dirty().clear();
  return c;
}

StrokeParams params_for(const Canvas& c) {
  StrokeParams p;
  const Camera& cam = c.camera();
  p.turtle.max_substep = cam.pixel_size_at(dot(vec3{} - cam.eye(), cam.forward())) * 3 / 2;
  return p;
}

// A straight pen path in pixels, `steps` samples 5 ms apart, pressure 3/4.
Stroke draw_line(StrokeWalker& w, double x0, double y0, double x1, double y1, int steps,
                 const Brush& brush = {}, uint32_t seed = 0) {
  w.begin(brush, seed);
  for (int i = 0; i <= steps; ++i) {
    const double t = double(i) / steps;
    w.to(px(x0 + (x1 - x0) * t), px(y0 + (y1 - y0) * t), fx::ratio(3, 4), int64_t(i) * 5000);
  }
  w.end();
  return Stroke{w.brush(), w.seed(), w.points()};
}

double screen_distance(const Camera& cam, const vec3& a, const vec3& b) {
  const Projected pa = cam.project(a), pb = cam.project(b);
  return std::hypot(d(pa.x - pb.x), d(pa.y - pb.y));
}

// The farthest any point of `a` lies from the polyline of `b`, in pixels.
double farthest_from(const Camera& cam, const Stroke& a, const Stroke& b) {
  double worst = 0;
  for (const StrokePoint& p : a.points) {
    const Projected q = cam.project(p.point);
    double best = 1e9;
    for (size_t i = 1; i < b.points.size(); ++i) {
      const Projected s0 = cam.project(b.points[i - 1].point), s1 = cam.project(b.points[i].point);
      const double ax = d(s1.x - s0.x), ay = d(s1.y - s0.y), bx = d(q.x - s0.x), by = d(q.y - s0.y);
      const double len2 = ax * ax + ay * ay;
      const double t = len2 > 0 ? std::fmin(1, std::fmax(0, (ax * bx + ay * by) / len2)) : 0;
      best = std::fmin(best, std::hypot(bx - ax * t, by - ay * t));
    }
    worst = std::fmax(worst, best);
  }
  return worst;
}

int starts(const Stroke& s) {
  int n = 0;
  for (const StrokePoint& p : s.points) n += p.starts;
  return n;
}

void skeleton_lies_on_the_surface(void**) {
  auto c = make_canvas(unit_sphere);
  const StrokeParams p = params_for(*c);
  StrokeWalker w(*c, p);
  const Stroke s = draw_line(w, 120, 100, 200, 140, 40);
  assert_true(s.points.size() > 40);
  assert_true(s.points.front().starts && !s.points.front().pen_down);
  assert_int_equal(starts(s), 1);
  int64_t last_t = -1;
  for (size_t i = 0; i < s.points.size(); ++i) {
    const StrokePoint& q = s.points[i];
    assert_true(std::fabs(d(unit_sphere.value(q.point))) < 0.002);
    assert_true(std::fabs(d(length(q.normal)) - 1) < 0.002);
    assert_true(d(dot(q.normal, normalize(q.point))) > 0.999);
    assert_true(q.t_us >= last_t && q.t_us <= 40 * 5000);
    last_t = q.t_us;
    assert_true(q.pressure == fx::ratio(3, 4));
    if (i > 1) {
      // A spacing apart along the surface, drawn all the way.
      const double step = d(length(q.point - s.points[i - 1].point));
      assert_true(step <= d(p.turtle.max_substep) * 1.6 + 1e-4);
      assert_true(q.pen_down);
    }
  }
  // It ends at the pen's last point.
  vec3 last, n;
  assert_true(c->pick(px(200), px(140), last, n));
  assert_true(screen_distance(c->camera(), s.points.back().point, last) < 0.5);
}

// Fast strokes (few samples far apart) and slow ones (many close together) give the same line.
void fast_and_slow_give_the_same_line(void**) {
  auto c = make_canvas(unit_sphere);
  StrokeWalker w(*c, params_for(*c));
  const Stroke slow = draw_line(w, 115, 95, 205, 140, 240);
  const Stroke fast = draw_line(w, 115, 95, 205, 140, 6);
  assert_true(farthest_from(c->camera(), fast, slow) < 0.5);
  assert_true(farthest_from(c->camera(), slow, fast) < 0.5);
  const double ratio = double(fast.points.size()) / double(slow.points.size());
  assert_true(ratio > 0.9 && ratio < 1.1);
}

// Each pen point extends the walk at once and is composited and marked dirty.
void drawing_is_live(void**) {
  auto c = make_canvas(unit_sphere);
  StrokeWalker w(*c, params_for(*c));
  w.begin(Brush{});
  size_t before = 0;
  for (int i = 0; i <= 20; ++i) {
    c->dirty().clear();
    w.to(px(120 + 4 * i), px(120), fx::ratio(1, 2), i * 5000);
    assert_true(w.points().size() > before);
    assert_true(c->dirty().size() > 0);
    before = w.points().size();
    vec3 pen, n;
    assert_true(c->pick(px(120 + 4 * i), px(120), pen, n));
    // The line is never more than a spacing behind the pen.
    assert_true(screen_distance(c->camera(), w.points().back().point, pen) < 2.5);
  }
  w.end();
  // Memory was allocated once: another stroke reuses it.
  const StrokePoint* storage = w.points().data();
  draw_line(w, 100, 100, 200, 100, 30);
  assert_ptr_equal(storage, w.points().data());
}

// Off the object the pen lifts; where it comes back the stroke goes on.
void leaving_the_object_lifts_the_pen(void**) {
  auto c = make_canvas(unit_sphere);
  StrokeWalker w(*c, params_for(*c));
  // Right across the screen: on, off the sphere's right side, on again? A horizontal line
  // through the middle enters and leaves once; a line with a detour outside leaves and comes back.
  w.begin(Brush{});
  int64_t t = 0;
  for (int x = 120; x <= 200; x += 4) w.to(px(x), px(120), fx::ratio(1, 2), t += 5000);
  for (int x = 200; x <= 319; x += 4) w.to(px(x), px(120), fx::ratio(1, 2), t += 5000);  // off the sphere
  for (int x = 319; x >= 230; x -= 4) w.to(px(x), px(60), fx::ratio(1, 2), t += 5000);   // still off
  for (int y = 60; y <= 120; y += 4) w.to(px(200), px(y), fx::ratio(1, 2), t += 5000);   // back on
  w.end();
  const Stroke s{w.brush(), w.seed(), w.points()};
  assert_int_equal(starts(s), 2);
}

// A small sphere in front of a big one: a stroke from the small one's face over its rim onto the
// big one behind lifts at the step in depth and goes on behind, without a piece across the gap.
void a_depth_step_lifts_the_pen(void**) {
  const Camera framing = Camera::framing(unit_sphere.bounds(), fx::from_int(20), fx::from_int(15), W, H);
  const vec3 small_centre = normalize(framing.eye()) * fx::ratio(16, 10);
  const Sphere small(small_centre, fx::ratio(3, 10));
  const Csg both(CsgOp::unite, unit_sphere, small);
  const Camera cam = Camera::framing(unit_sphere.bounds(), fx::from_int(20), fx::from_int(15), W, H);
  Canvas c(both, cam);
  c.render_background_rows(0, H);
  c.finish_background();
  StrokeWalker w(c, params_for(c));
  const Projected centre = cam.project(small_centre);
  const double cx = d(centre.x), cy = d(centre.y);
  const Stroke s = draw_line(w, cx, cy, cx + 70, cy, 70);
  assert_int_equal(starts(s), 2);
  for (size_t i = 1; i < s.points.size(); ++i) {
    if (!s.points[i].pen_down) continue;
    assert_true(d(length(s.points[i].point - s.points[i - 1].point)) < 0.05);
  }
}

bool same_pixels(const Canvas& a, const Canvas& b) {
  return std::memcmp(a.framebuffer(), b.framebuffer(), size_t(W) * H * 4) == 0;
}

// draw_stroke lays a stroke again from its skeleton: the same pixels, for every brush.
void a_stroke_draws_again_from_its_skeleton(void**) {
  auto live = make_canvas(unit_sphere);
  StrokeWalker w(*live, params_for(*live));
  std::vector<Stroke> strokes;
  Brush engraved;
  engraved.heading_noise = fx::ratio(4, 10);
  engraved.step_noise = fx::ratio(4, 10);
  Brush dashed;
  dashed.dash = fx::ratio(6, 100);
  dashed.gap = fx::ratio(4, 100);
  Brush toned;
  toned.tone = ToneMode::color;
  toned.style.color = 0xff603020;
  Brush wide;
  wide.tone = ToneMode::width;
  Brush eraser;
  eraser.style.eraser = true;
  strokes.push_back(draw_line(w, 90, 80, 230, 120, 50));
  strokes.push_back(draw_line(w, 90, 160, 230, 100, 50, engraved, 7));
  strokes.push_back(draw_line(w, 100, 60, 200, 190, 50, dashed));
  strokes.push_back(draw_line(w, 80, 130, 240, 130, 50, toned));
  strokes.push_back(draw_line(w, 160, 40, 160, 200, 50, wide));
  strokes.push_back(draw_line(w, 110, 100, 210, 140, 20, eraser));
  auto again = make_canvas(unit_sphere);
  for (const Stroke& s : strokes) draw_stroke(*again, s);
  assert_true(same_pixels(*live, *again));
}

int inked_pixels(const Canvas& c) {
  int n = 0;
  for (int i = 0; i < W * H; ++i) n += c.ink().pixels()[i] != 0;
  return n;
}

// On a turned view the skeleton is laid where it now is; what faces away stays hidden.
void a_turned_view_hides_the_far_side(void**) {
  auto front = make_canvas(unit_sphere, 20);
  StrokeWalker w(*front, params_for(*front));
  const Stroke s = draw_line(w, 130, 110, 190, 130, 30);
  auto behind = make_canvas(unit_sphere, 200);
  draw_stroke(*behind, s);
  assert_int_equal(inked_pixels(*behind), 0);
  auto side = make_canvas(unit_sphere, 60);
  draw_stroke(*side, s);
  const int seen = inked_pixels(*side), all = inked_pixels(*front);
  assert_true(seen > all / 4);
  // Each inked pixel of the turned view lies near a skeleton point projected into it.
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      if (side->ink().at(x, y) == 0) continue;
      double best = 1e9;
      for (const StrokePoint& p : s.points) {
        const Projected q = side->camera().project(p.point);
        best = std::fmin(best, std::hypot(d(q.x) - (x + 0.5), d(q.y) - (y + 0.5)));
      }
      assert_true(best < 4.5);
    }
}

void brushes_do_what_they_say(void**) {
  auto c = make_canvas(unit_sphere);
  StrokeWalker w(*c, params_for(*c));
  const Stroke plain = draw_line(w, 90, 120, 230, 120, 30);
  Brush noisy;
  noisy.heading_noise = fx::ratio(6, 10);
  noisy.step_noise = fx::ratio(1, 2);
  w.begin(noisy, 3, fx::ratio(5, 100));  // long walks between points: the noise shows
  for (int i = 0; i <= 30; ++i) w.to(px(90 + 140.0 * i / 30), px(120), fx::ratio(3, 4), i * 5000);
  w.end();
  const Stroke engraved{w.brush(), w.seed(), w.points()};
  const double wander = farthest_from(c->camera(), engraved, plain);
  assert_true(wander > 0.3 && wander < 6);
  // The same seed walks the same way; another walks another.
  w.begin(noisy, 3, fx::ratio(5, 100));
  for (int i = 0; i <= 30; ++i) w.to(px(90 + 140.0 * i / 30), px(120), fx::ratio(3, 4), i * 5000);
  w.end();
  assert_int_equal(w.points().size(), engraved.points.size());
  for (size_t i = 0; i < engraved.points.size(); ++i) assert_true(w.points()[i].point == engraved.points[i].point);

  // Dashes: along the stroke, inked and bare stretches alternate.
  auto dc = make_canvas(unit_sphere);
  StrokeWalker dw(*dc, params_for(*dc));
  Brush dashed;
  dashed.dash = fx::ratio(1, 10);
  dashed.gap = fx::ratio(1, 10);
  const Stroke ds = draw_line(dw, 90, 120, 230, 120, 30, dashed);
  int changes = 0;
  bool inked = false;
  for (const StrokePoint& p : ds.points) {
    const Projected q = dc->camera().project(p.point);
    const bool here = dc->ink().at(q.x.to_int_floor(), q.y.to_int_floor()) != 0;
    changes += here != inked;
    inked = here;
  }
  assert_true(changes >= 6);

  // Width by tone: the line is wider near the rim than where it faces the eye.
  auto tc = make_canvas(unit_sphere, 0, 0);
  StrokeWalker tw(*tc, params_for(*tc));
  Brush wide;
  wide.tone = ToneMode::width;
  wide.style.max_width = fx::from_int(9);
  draw_line(tw, 60, 120, 260, 120, 60, wide);
  const auto column_ink = [&](int x) {
    int n = 0;
    for (int y = 0; y < H; ++y) n += tc->ink().at(x, y) != 0;
    return n;
  };
  assert_true(column_ink(80) >= column_ink(160) + 2);
  assert_true(column_ink(240) >= column_ink(160) + 2);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(skeleton_lies_on_the_surface),
      cmocka_unit_test(fast_and_slow_give_the_same_line),
      cmocka_unit_test(drawing_is_live),
      cmocka_unit_test(leaving_the_object_lifts_the_pen),
      cmocka_unit_test(a_depth_step_lifts_the_pen),
      cmocka_unit_test(a_stroke_draws_again_from_its_skeleton),
      cmocka_unit_test(a_turned_view_hides_the_far_side),
      cmocka_unit_test(brushes_do_what_they_say),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
