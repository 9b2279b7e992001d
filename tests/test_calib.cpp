// Pen-to-screen mapping: the tablet area is fitted into the screen with its aspect ratio kept
// and centred, rotations turn it about the screen's centre, and extreme ranges do not overflow.
// Expected positions are worked out here from the geometry (in doubles), not from the code.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <algorithm>

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
// cmocka 1.1's header has no C++ linkage block of its own.
extern "C" {
#include <cmocka.h>
}

#include "calib/calib.hpp"
#include "tests/support/fixed_double.hpp"

using furrow::fx;
using furrow::calib::Area;
using furrow::calib::PenToScreen;
using furrow::calib::Rotation;
using furrow_test::to_d;

namespace {


// Within half a raw unit (2^-17 pixel) of the exact position: correctly rounded.
void expect_near(fx got, double want, const char* what) {
  if (std::fabs(got.raw - want * 65536.0) > 0.5001) {  // rounded to nearest
    print_error("%s: got %.6f, want %.6f\n", what, to_d(got), want);
    fail();
  }
}

void expect_map(const PenToScreen& m, int32_t x, int32_t y, double want_x, double want_y) {
  fx px, py;
  m.map(x, y, px, py);
  char what[96];
  std::snprintf(what, sizeof what, "(%d, %d) x", int(x), int(y));
  expect_near(px, want_x, what);
  std::snprintf(what, sizeof what, "(%d, %d) y", int(x), int(y));
  expect_near(py, want_y, what);
}

const Area intuos{0, 0, 44704, 27940};

// A 16:10 tablet on a 16:9 screen: the height limits, bars left and right.
void wide_screen_pillarbox(void**) {
  const PenToScreen m(intuos, 1920, 1080);
  const double s = 1079.0 / 27940.0;  // first to last pixel centre over the tablet's height
  const double left = 960.0 - 22352.0 * s;
  expect_map(m, 0, 0, left, 0.5);
  expect_map(m, 44704, 0, 1920.0 - left, 0.5);
  expect_map(m, 0, 27940, left, 1079.5);
  expect_map(m, 44704, 27940, 1920.0 - left, 1079.5);
  expect_map(m, 22352, 13970, 960.0, 540.0);  // centre to centre, exactly
  fx cx, cy;
  m.map(22352, 13970, cx, cy);
  assert_int_equal(cx.raw, 960 * 65536);
  assert_int_equal(cy.raw, 540 * 65536);
  // Square pixels: a millimetre across is as long as a millimetre down.
  fx ax, ay, bx, by, dx, dy;
  m.map(10000, 10000, ax, ay);
  m.map(12000, 10000, bx, by);
  m.map(10000, 12000, dx, dy);
  assert_true(std::abs((bx - ax).raw - (dy - ay).raw) <= 1);
  assert_int_equal(by.raw, ay.raw);
  assert_int_equal(dx.raw, ax.raw);
}

// The same tablet on a 4:3 screen: the width limits, bars above and below.
void narrow_screen_letterbox(void**) {
  const PenToScreen m(intuos, 1024, 768);
  const double s = 1023.0 / 44704.0;
  const double top = 384.0 - 13970.0 * s;
  expect_map(m, 0, 0, 0.5, top);
  expect_map(m, 44704, 27940, 1023.5, 768.0 - top);
  expect_map(m, 22352, 13970, 512.0, 384.0);
  expect_map(m, 11176, 0, 0.5 + 11176.0 * s, top);
  // Outside the area it keeps going (off-screen), it does not clamp.
  expect_map(m, -44704, 13970, 512.0 - 1.5 * 44704.0 * s, 384.0);
}

// An area that exactly matches a portrait screen once rotated: every corner goes to a corner
// pixel centre, as described in calib.hpp.
void rotations_turn_the_tablet(void**) {
  const Area a{0, 0, 2000, 1000};  // landscape 2:1
  // none and half on a landscape screen that fits exactly
  const PenToScreen none(a, 2001, 1001, Rotation::none);
  expect_map(none, 0, 0, 0.5, 0.5);
  expect_map(none, 2000, 0, 2000.5, 0.5);
  expect_map(none, 0, 1000, 0.5, 1000.5);
  expect_map(none, 1234, 567, 1234.5, 567.5);
  const PenToScreen half(a, 2001, 1001, Rotation::half);
  expect_map(half, 0, 0, 2000.5, 1000.5);  // the tablet's top-left is at the bottom-right
  expect_map(half, 2000, 0, 0.5, 1000.5);
  expect_map(half, 1234, 567, 2001 - 1234.5, 1001 - 567.5);
  // Quarter turns on a portrait screen 1:2.
  const PenToScreen cw(a, 1001, 2001, Rotation::cw90);
  expect_map(cw, 0, 0, 1000.5, 0.5);     // top-left of the tablet: top-right of the screen
  expect_map(cw, 2000, 0, 1000.5, 2000.5);  // its top edge runs down the screen's right side
  expect_map(cw, 0, 1000, 0.5, 0.5);
  expect_map(cw, 2000, 1000, 0.5, 2000.5);
  expect_map(cw, 1000, 500, 500.5, 1000.5);
  const PenToScreen ccw(a, 1001, 2001, Rotation::ccw90);
  expect_map(ccw, 0, 0, 0.5, 2000.5);  // top-left of the tablet: bottom-left of the screen
  expect_map(ccw, 2000, 0, 0.5, 0.5);
  expect_map(ccw, 0, 1000, 1000.5, 2000.5);
  expect_map(ccw, 2000, 1000, 1000.5, 0.5);
  assert_true(ccw.rotation() == Rotation::ccw90);
}

// Every rotation keeps the centre and the aspect ratio on any screen, and a half turn is the
// exact mirror of no turn.
void rotations_keep_centre_and_scale(void**) {
  const Rotation all[] = {Rotation::none, Rotation::cw90, Rotation::half, Rotation::ccw90};
  for (Rotation r : all) {
    const PenToScreen m(intuos, 1280, 1024, r);
    fx cx, cy;
    m.map(22352, 13970, cx, cy);
    assert_int_equal(cx.raw, 640 * 65536);
    assert_int_equal(cy.raw, 512 * 65536);
    // The tablet's long side lies along the screen's x for none/half and along y for the
    // quarter turns; the fit is limited by whichever screen side runs out first.
    const bool quarter = r == Rotation::cw90 || r == Rotation::ccw90;
    const double s = quarter ? std::min(1279.0 / 27940.0, 1023.0 / 44704.0) : std::min(1279.0 / 44704.0, 1023.0 / 27940.0);
    fx x0, y0, x1, y1;
    m.map(0, 0, x0, y0);
    m.map(44704, 27940, x1, y1);
    const double w = std::fabs(to_d(x1) - to_d(x0)), h = std::fabs(to_d(y1) - to_d(y0));
    assert_true(std::fabs((quarter ? h : w) - 44704.0 * s) < 1e-4);
    assert_true(std::fabs((quarter ? w : h) - 27940.0 * s) < 1e-4);
  }
  const PenToScreen none(intuos, 1920, 1080, Rotation::none), half(intuos, 1920, 1080, Rotation::half);
  for (int32_t x = -1000; x <= 46000; x += 977)
    for (int32_t y = -1000; y <= 29000; y += 1231) {
      fx ax, ay, bx, by;
      none.map(x, y, ax, ay);
      half.map(x, y, bx, by);
      assert_int_equal(ax.raw + bx.raw, 1920 * 65536);
      assert_int_equal(ay.raw + by.raw, 1080 * 65536);
    }
}

// Ranges at the ends of int32 and of the screen do not overflow (UBSan checks the arithmetic).
void extreme_ranges(void**) {
  const PenToScreen big(Area{0, 0, 65535, 65535}, 3840, 2160);
  const double s = 2159.0 / 65535.0;
  expect_map(big, 0, 0, 1920.0 - 32767.5 * s, 0.5);
  expect_map(big, 65535, 65535, 1920.0 + 32767.5 * s, 2159.5);
  expect_map(big, 40000, 1234, 1920.0 + (40000 - 32767.5) * s, 1080.0 + (1234 - 32767.5) * s);

  const PenToScreen neg(Area{-32768, -20000, 32767, 20000}, 800, 600);
  const double sn = std::min(799.0 / 65535.0, 599.0 / 40000.0);
  expect_map(neg, -32768, -20000, 400.0 - 32767.5 * sn, 300.0 - 20000.0 * sn);
  expect_map(neg, 32767, 20000, 400.0 + 32767.5 * sn, 300.0 + 20000.0 * sn);
  expect_map(neg, -1, 0, 400.0 - 0.5 * sn, 300.0);

  // The whole int32 range on the largest screen.
  const PenToScreen all(Area{INT32_MIN, INT32_MIN, INT32_MAX, INT32_MAX}, 32767, 32767);
  expect_map(all, INT32_MIN, INT32_MIN, 0.5, 0.5);
  expect_map(all, INT32_MAX, INT32_MAX, 32766.5, 32766.5);
  expect_map(all, 0, 0, 16383.5 + 0.5 * 32766.0 / 4294967295.0, 16383.5 + 0.5 * 32766.0 / 4294967295.0);

  // A tiny area and a far-away point: the result saturates instead of wrapping.
  const Rotation all_rotations[] = {Rotation::none, Rotation::cw90, Rotation::half, Rotation::ccw90};
  for (Rotation r : all_rotations) {
    const PenToScreen tiny(Area{0, 0, 1, 1}, 32767, 32767, r);
    fx px, py;
    tiny.map(INT32_MAX, INT32_MIN, px, py);
    assert_true(px == fx::max() || px == fx::min());
    assert_true(py == fx::max() || py == fx::min());
    tiny.map(INT32_MIN, INT32_MAX, px, py);
    assert_true(px == fx::max() || px == fx::min());
  }
}

void degenerate_inputs(void**) {
  // A point-sized area maps to the centre.
  const PenToScreen point(Area{5, 5, 5, 5}, 640, 480);
  expect_map(point, 5, 5, 320.0, 240.0);
  expect_map(point, 1000, -1000, 320.0, 240.0);
  // A line-shaped area: the one real axis decides the scale.
  const PenToScreen line(Area{0, 7, 1000, 7}, 1001, 500);
  expect_map(line, 0, 7, 0.5, 250.0);
  expect_map(line, 1000, 7, 1000.5, 250.0);
  expect_map(line, 500, 8, 500.5, 251.0);
  // Swapped bounds are the same area.
  const PenToScreen swapped(Area{44704, 27940, 0, 0}, 1920, 1080);
  const PenToScreen straight(intuos, 1920, 1080);
  for (int32_t x : {0, 1, 20000, 44704}) {
    fx ax, ay, bx, by;
    swapped.map(x, 333, ax, ay);
    straight.map(x, 333, bx, by);
    assert_int_equal(ax.raw, bx.raw);
    assert_int_equal(ay.raw, by.raw);
  }
  // Screens of no size are one pixel.
  const PenToScreen none(intuos, 0, -5);
  assert_int_equal(none.screen_width(), 1);
  assert_int_equal(none.screen_height(), 1);
  expect_map(none, 0, 0, 0.5, 0.5);
  expect_map(none, 44704, 27940, 0.5, 0.5);
  // The default mapping is the identity.
  const PenToScreen id;
  expect_map(id, 123, -45, 123.0, -45.0);
}

// Moving the pen right or down never moves the point left or up.
void monotonic(void**) {
  const PenToScreen m(intuos, 1366, 768);
  fx last_x = fx::min(), last_y = fx::min();
  for (int32_t v = -100; v <= 45000; v += 7) {
    fx px, py;
    m.map(v, v * 27940 / 44704, px, py);
    assert_true(px >= last_x && py >= last_y);
    last_x = px;
    last_y = py;
  }
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(wide_screen_pillarbox),      cmocka_unit_test(narrow_screen_letterbox),
      cmocka_unit_test(rotations_turn_the_tablet),  cmocka_unit_test(rotations_keep_centre_and_scale),
      cmocka_unit_test(extreme_ranges),             cmocka_unit_test(degenerate_inputs),
      cmocka_unit_test(monotonic),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
