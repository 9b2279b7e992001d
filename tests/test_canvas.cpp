// The canvas maps screen strokes onto the object: hits lie on the surface, pieces are short,
// the pen lifts where the stroke leaves the object, and every changed pixel is reported dirty.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
// cmocka 1.1 declares most of its API without C linkage.
extern "C" {
#include <cmocka.h>
}

#include "device/canvas/canvas.hpp"
#include "tests/support/canvas.hpp"
#include "tests/support/fixed_double.hpp"

using namespace furrow;
using furrow_test::to_d;
using furrow_test::unit_sphere;

namespace {

constexpr int W = 320, H = 240;
std::unique_ptr<Canvas> make_canvas(const Field& field) {
  return furrow_test::drawn_canvas(field, fx::from_int(20), fx::from_int(15), W, H);
}

void stroke(Canvas& c, double x0, double y0, double x1, double y1, int steps, PenStyle style = {}) {
  c.stroke_begin(style);
  for (int i = 0; i <= steps; ++i) {
    const double t = double(i) / steps;
    c.stroke_to(fx::from_raw(int32_t(std::lround((x0 + (x1 - x0) * t) * 65536))),
                fx::from_raw(int32_t(std::lround((y0 + (y1 - y0) * t) * 65536))), fx::ratio(3, 4));
  }
  c.stroke_end();
}

bool inside_dirty(const Canvas& c, int x, int y) {
  for (const Rect& r : const_cast<Canvas&>(c).dirty())
    if (x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1) return true;
  return false;
}

void skeleton_lies_on_the_sphere(void**) {
  auto c = make_canvas(unit_sphere);
  stroke(*c, W * 0.3, H * 0.5, W * 0.7, H * 0.45, 40);
  const auto& sk = c->skeleton();
  assert_true(sk.size() > 40);  // subdivision adds points between samples
  for (const SkeletonPoint& p : sk) {
    const double r = std::sqrt(to_d(p.point.x) * to_d(p.point.x) + to_d(p.point.y) * to_d(p.point.y) + to_d(p.point.z) * to_d(p.point.z));
    assert_true(std::fabs(r - 1.0) < 0.002);
    // The normal of a sphere points away from its centre.
    const double n_dot = (to_d(p.normal.x) * to_d(p.point.x) + to_d(p.normal.y) * to_d(p.point.y) + to_d(p.normal.z) * to_d(p.point.z)) / r;
    assert_true(n_dot > 0.999);
  }
  // Pieces drawn with the pen down are short on screen.
  for (size_t i = 1; i < sk.size(); ++i) {
    if (!sk[i].pen_down) continue;
    const Projected a = c->camera().project(sk[i - 1].point), b = c->camera().project(sk[i].point);
    const double len = std::hypot(to_d(a.x) - to_d(b.x), to_d(a.y) - to_d(b.y));
    assert_true(len <= 6.0);
  }
  assert_false(sk.front().pen_down);
}

void ink_changes_only_dirty_pixels(void**) {
  auto c = make_canvas(unit_sphere);
  std::vector<uint32_t> before(c->framebuffer(), c->framebuffer() + W * H);
  stroke(*c, W * 0.35, H * 0.3, W * 0.6, H * 0.7, 30);
  assert_true(c->dirty().size() > 0);
  int changed = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      if (c->framebuffer()[y * W + x] != before[y * W + x]) {
        ++changed;
        assert_true(inside_dirty(*c, x, y));
      }
  assert_true(changed > 100);
  // Inside the dirty rectangles the frame is exactly ink over background.
  std::vector<uint32_t> background(W * H, 0), expect(W * H, 0);
  for (int y = 0; y < H; ++y) c->surface().background_row(y, 0, W, background.data() + size_t(y) * W);
  composite(background.data(), c->ink(), expect.data(), Rect{0, 0, W, H});
  for (const Rect& r : c->dirty())
    for (int y = r.y0; y < r.y1; ++y)
      for (int x = r.x0; x < r.x1; ++x) assert_int_equal(c->framebuffer()[y * W + x], expect[y * W + x]);
}

void stroke_off_the_object_draws_nothing(void**) {
  auto c = make_canvas(unit_sphere);
  stroke(*c, 2, 2, 40, 10, 20);  // a corner of the image, far from the sphere
  assert_int_equal(c->skeleton_size(), 0);
  assert_int_equal(c->dirty().size(), 0);
}

void pen_lifts_where_the_stroke_leaves_the_object(void**) {
  auto c = make_canvas(unit_sphere);
  // Across the whole width: starts off, crosses the sphere, leaves it, ends off.
  stroke(*c, 2, H * 0.5, W - 2, H * 0.5, 200);
  const auto& sk = c->skeleton();
  assert_true(sk.size() > 10);
  int lifts = 0;
  for (const SkeletonPoint& p : sk) lifts += p.pen_down ? 0 : 1;
  assert_int_equal(lifts, 1);  // only the start of the run over the sphere
  // A second stroke leaving and re-entering: off-object samples in the middle split it.
  c->clear_ink();
  c->stroke_begin({});
  const double ys[] = {0.5, 0.5, 0.02, 0.02, 0.5, 0.5};
  for (double y : ys) c->stroke_to(fx::from_int(W / 2), fx::from_raw(int32_t(y * H * 65536)), fx::ratio(1, 2));
  c->stroke_end();
  lifts = 0;
  for (const SkeletonPoint& p : c->skeleton()) lifts += p.pen_down ? 0 : 1;
  assert_int_equal(lifts, 2);
}

void silhouette_lifts_the_pen(void**) {
  // A torus seen from the side: a stroke from the near side of the tube onto the far rim
  // jumps across the hole; the normal test or the jump test must lift the pen there.
  const Torus torus({fx{}, fx{}, fx{}}, fx::ratio(7, 10), fx::ratio(3, 10));
  const Camera cam = Camera::framing(torus.bounds(), fx{}, fx::from_int(35), W, H);
  Canvas c(torus, cam);
  c.render_background_rows(0, H);
  c.finish_background();
  // Vertical stroke through the centre column: near tube, hole (background), far tube.
  c.stroke_begin({});
  int hits = 0;
  for (int y = 10; y < H - 10; y += 2) {
    c.stroke_to(fx::from_int(W / 2), fx::from_int(y), fx::ratio(1, 2));
    hits += c.surface().depth[size_t(y) * W + W / 2] != depth_none ? 1 : 0;
  }
  c.stroke_end();
  int lifts = 0;
  for (const SkeletonPoint& p : c.skeleton()) lifts += p.pen_down ? 0 : 1;
  assert_true(hits > 10);
  assert_true(lifts >= 2);
}

void eraser_removes_ink(void**) {
  auto c = make_canvas(unit_sphere);
  stroke(*c, W * 0.4, H * 0.5, W * 0.6, H * 0.5, 20);
  int inked = 0;
  for (int i = 0; i < W * H; ++i) inked += (c->ink().pixels()[i] >> 24) != 0;
  assert_true(inked > 50);
  PenStyle eraser;
  eraser.eraser = true;
  eraser.min_width = eraser.max_width = fx::from_int(20);
  stroke(*c, W * 0.38, H * 0.5, W * 0.62, H * 0.5, 20, eraser);
  int left = 0;
  for (int i = 0; i < W * H; ++i) left += (c->ink().pixels()[i] >> 24) != 0;
  assert_int_equal(left, 0);
}

void drawing_is_deterministic_and_does_not_allocate(void**) {
  auto a = make_canvas(unit_sphere), b = make_canvas(unit_sphere);
  const SkeletonPoint* storage = a->skeleton().data();
  for (int k = 0; k < 20; ++k) {
    stroke(*a, W * 0.3 + k, H * 0.3, W * 0.7 - k, H * 0.7, 25);
    stroke(*b, W * 0.3 + k, H * 0.3, W * 0.7 - k, H * 0.7, 25);
  }
  assert_ptr_equal(storage, a->skeleton().data());
  assert_memory_equal(a->framebuffer(), b->framebuffer(), size_t(W) * H * 4);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(skeleton_lies_on_the_sphere),
      cmocka_unit_test(ink_changes_only_dirty_pixels),
      cmocka_unit_test(stroke_off_the_object_draws_nothing),
      cmocka_unit_test(pen_lifts_where_the_stroke_leaves_the_object),
      cmocka_unit_test(silhouette_lifts_the_pen),
      cmocka_unit_test(eraser_removes_ink),
      cmocka_unit_test(drawing_is_deterministic_and_does_not_allocate),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
