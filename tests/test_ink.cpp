// The ink raster: coverage profile of wide and thin capsules, per-vertex width and colour,
// depth rejection, tight touched rectangles, joints that do not darken, clipping far off the
// layer, the eraser, the dirty-rectangle tracker and compositing. Expected values come from
// the geometry (distances computed here in double), never from the code under test.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "tests/support/evemu.hpp"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
// cmocka 1.1 declares part of its API without C linkage.
extern "C" {
#include <cmocka.h>
}

#include "device/ink/ink.hpp"
#include "tests/support/fixed_double.hpp"

using namespace furrow;
using furrow_test::to_fx;

namespace {


InkVertex V(double x, double y, double width, Rgba color = 0xff000000u, double depth = 0) {
  return {to_fx(x), to_fx(y), to_fx(depth), to_fx(width), color};
}

int alpha_at(const InkLayer& l, int x, int y) { return int(l.at(x, y) >> 24); }
int channel(Rgba p, int shift) { return int((p >> shift) & 0xff); }

double clamp01(double v) { return v < 0 ? 0 : (v > 1 ? 1 : v); }

// Coverage the documented model gives a pixel centre at distance `d` from the axis of a
// capsule of width w: one-pixel box filter at the edge, sub-pixel widths fade.
double model_coverage(double d, double w) {
  const double shape = std::max(w, 1.0);
  return clamp01(shape / 2 + 0.5 - d) * std::min(w, 1.0);
}

double distance_to_segment(double px, double py, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay;
  const double l2 = dx * dx + dy * dy;
  const double t = l2 > 0 ? clamp01(((px - ax) * dx + (py - ay) * dy) / l2) : 0;
  return std::hypot(px - ax - t * dx, py - ay - t * dy);
}

struct Lcg {
  uint64_t s;
  explicit Lcg(uint64_t seed) : s(seed) {}
  uint32_t next() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return uint32_t(s >> 33);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * (next() / 2147483648.0); }
  int range(int lo, int hi) { return lo + int(next() % uint32_t(hi - lo + 1)); }
};

std::vector<Rgba> snapshot(const InkLayer& l) {
  return std::vector<Rgba>(l.pixels(), l.pixels() + size_t(l.width()) * l.height());
}

// Bounding box of the pixels that differ between two snapshots.
Rect changed_box(const std::vector<Rgba>& before, const InkLayer& l) {
  Rect box{INT32_MAX, INT32_MAX, -1, -1};
  bool any = false;
  for (int y = 0; y < l.height(); ++y)
    for (int x = 0; x < l.width(); ++x)
      if (before[size_t(y) * l.width() + x] != l.at(x, y)) {
        any = true;
        box.x0 = std::min(box.x0, x), box.y0 = std::min(box.y0, y);
        box.x1 = std::max(box.x1, x + 1), box.y1 = std::max(box.y1, y + 1);
      }
  return any ? box : Rect{};
}

bool contains(const Rect& outer, const Rect& inner) {
  return inner.empty() || (outer.x0 <= inner.x0 && outer.y0 <= inner.y0 && outer.x1 >= inner.x1 && outer.y1 >= inner.y1);
}

int max_channel_difference(const InkLayer& a, const InkLayer& b) {
  int worst = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x)
      for (int s = 0; s < 32; s += 8) worst = std::max(worst, std::abs(channel(a.at(x, y), s) - channel(b.at(x, y), s)));
  return worst;
}

// ---------------------------------------------------------------------------------------------

void horizontal_segment_coverage(void**) {
  InkLayer l;
  l.resize(120, 100);
  for (const double w : {0.5, 1.0, 2.0, 3.5, 6.0, 9.0}) {
    for (const double line_y : {50.0, 50.5, 50.25}) {
      l.clear();
      const Rect r = l.draw_segment(V(20, line_y, w), V(100, line_y, w), nullptr, fx{});
      assert_false(r.empty());
      for (int x = 0; x < l.width(); ++x) {
        const double xc = x + 0.5;
        double column_sum = 0;
        for (int y = 0; y < l.height(); ++y) {
          const double yc = y + 0.5;
          const int a = alpha_at(l, x, y);
          const double d = distance_to_segment(xc, yc, 20, line_y, 100, line_y);
          if (d >= w / 2 + 1) {
            if (a != 0) fail_msg("w=%.2f y=%.2f: pixel (%d,%d) at %.2f from the axis has alpha %d", w, line_y, x, y, d, a);
          } else if (xc > 20 && xc < 100) {
            // Beside the axis (not at the caps) the profile is the exact box filter.
            const double expect = 255 * model_coverage(std::fabs(yc - line_y), w);
            if (std::fabs(a - expect) > 2)
              fail_msg("w=%.2f y=%.2f: pixel (%d,%d) alpha %d, expected %.1f", w, line_y, x, y, a, expect);
          } else {
            // Round caps: coverage by the distance to the end point.
            const double expect = 255 * model_coverage(d, w);
            if (std::fabs(a - expect) > 3)
              fail_msg("w=%.2f cap pixel (%d,%d) alpha %d, expected %.1f", w, x, y, a, expect);
          }
          column_sum += a / 255.0;
        }
        // Away from the caps a column holds exactly `w` pixels' worth of ink.
        if (xc > 22 + w && xc < 98 - w && std::fabs(column_sum - w) > 0.03)
          fail_msg("w=%.2f y=%.2f: column %d holds %.3f px of ink", w, line_y, x, column_sum);
        if (w >= 2 && xc > 22 && xc < 98) assert_int_equal(alpha_at(l, x, int(line_y)), 255);  // the core
      }
    }
  }
}

void oblique_segment_coverage(void**) {
  InkLayer l;
  l.resize(160, 160);
  const double ax = 12.3, ay = 20.7, bx = 141.9, by = 118.2, w = 4.5;
  l.draw_segment(V(ax, ay, w), V(bx, by, w), nullptr, fx{});
  int checked = 0;
  for (int y = 0; y < l.height(); ++y)
    for (int x = 0; x < l.width(); ++x) {
      const double d = distance_to_segment(x + 0.5, y + 0.5, ax, ay, bx, by);
      const int a = alpha_at(l, x, y);
      const double expect = 255 * model_coverage(d, w);
      if (std::fabs(a - expect) > 3) fail_msg("pixel (%d,%d) at %.3f: alpha %d, expected %.1f", x, y, d, a, expect);
      checked += expect > 0 && expect < 255;
    }
  assert_true(checked > 300);  // plenty of antialiased edge pixels were compared
}

void thin_lines_fade_instead_of_vanishing(void**) {
  InkLayer l;
  l.resize(200, 60);
  for (const double w : {0.15, 0.3, 0.6, 0.9}) {
    l.clear();
    // Slightly sloped, so the line crosses pixel rows at every phase.
    l.draw_segment(V(10, 20.1, w), V(190, 37.9, w), nullptr, fx{});
    const double slope = (37.9 - 20.1) / 180.0;
    const double per_column = w * std::sqrt(1 + slope * slope);  // vertical thickness of the line
    for (int x = 15; x < 185; ++x) {
      double sum = 0;
      int peak = 0;
      for (int y = 0; y < l.height(); ++y) {
        sum += alpha_at(l, x, y) / 255.0;
        peak = std::max(peak, alpha_at(l, x, y));
      }
      if (std::fabs(sum - per_column) > 0.02 + 0.03 * per_column)
        fail_msg("w=%.2f column %d holds %.3f px of ink, expected %.3f", w, x, sum, per_column);
      // Faint: no pixel gets more than the line's own width of coverage.
      if (peak > 255 * w + 2) fail_msg("w=%.2f column %d peak alpha %d", w, x, peak);
    }
  }
  // Zero width draws nothing.
  l.clear();
  assert_true(l.draw_segment(V(10, 20, 0), V(190, 40, 0), nullptr, fx{}).empty());
  for (int i = 0; i < l.width() * l.height(); ++i) assert_int_equal(l.pixels()[i], 0);
}

// A segment whose width crosses one pixel is laid as two pieces of one stroke, and a pixel both
// cover is blended differently in the two orders; the raster lays the far piece first on every
// machine. This segment of the demo recording (tests/golden/seashell-demo.hash) came out one
// level apart on aarch64 while both pieces were arguments of one call.
void width_crossing_a_pixel_is_laid_far_piece_first(void**) {
  InkLayer l;
  l.resize(640, 400);
  const InkVertex a{fx::from_raw(14225410), fx::from_raw(9458100), fx::from_raw(279548), fx::from_raw(65022), 0xff2b2f3a};
  const InkVertex b{fx::from_raw(14245798), fx::from_raw(9449477), fx::from_raw(279333), fx::from_raw(71781), 0xff2b2f3a};
  assert_true(a.width < 1_fx && b.width > 1_fx);
  l.draw_segment(a, b, nullptr, fx{});
  assert_int_equal(l.at(217, 143), 0x590f1014u);  // the near piece first gives 0x59101114
  assert_int_equal(l.at(217, 144), 0xb51f2129u);
}

void width_is_interpolated_between_vertices(void**) {
  InkLayer l;
  l.resize(240, 120);
  struct Case {
    double w0, w1;
  };
  for (const Case c : {Case{2, 10}, Case{9, 3}, Case{0.25, 4}}) {
    l.clear();
    l.draw_segment(V(20, 60, c.w0), V(220, 60, c.w1), nullptr, fx{});
    for (int x = 30; x < 210; ++x) {
      const double xc = x + 0.5;
      const double w = c.w0 + (c.w1 - c.w0) * (xc - 20) / 200;
      double sum = 0;
      for (int y = 0; y < l.height(); ++y) sum += alpha_at(l, x, y) / 255.0;
      if (std::fabs(sum - w) > 0.08) fail_msg("widths %.2f..%.2f: column %d holds %.3f, expected %.3f", c.w0, c.w1, x, sum, w);
    }
  }
  // A short piece whose end disc contains the other end: the bigger disc.
  l.clear();
  l.draw_segment(V(100, 60, 30), V(104, 60, 2), nullptr, fx{});
  for (int y = 0; y < l.height(); ++y)
    for (int x = 0; x < l.width(); ++x) {
      const double expect = 255 * model_coverage(std::hypot(x + 0.5 - 100, y + 0.5 - 60), 30);
      if (std::fabs(alpha_at(l, x, y) - expect) > 3) fail_msg("disc pixel (%d,%d) alpha %d, expected %.1f", x, y, alpha_at(l, x, y), expect);
    }
}

// Signed distance to the union of discs along a -> b with linearly varying radius, by brute
// force over the parameter: exact outside the shape, an upper bound inside it.
double union_of_discs_distance(double px, double py, double ax, double ay, double ra, double bx, double by, double rb) {
  double best = 1e300;
  for (int i = 0; i <= 1000; ++i) {
    const double t = i / 1000.0;
    best = std::min(best, std::hypot(px - (ax + (bx - ax) * t), py - (ay + (by - ay) * t)) - (ra + (rb - ra) * t));
  }
  return best;
}

void tapered_piece_is_the_hull_of_its_end_discs(void**) {
  InkLayer l;
  l.resize(100, 100);
  struct Case {
    double ax, ay, wa, bx, by, wb;
  };
  for (const Case c : {Case{40.2, 50.6, 20, 57.1, 44.3, 4}, Case{30.5, 30.5, 3, 44.0, 62.7, 18}, Case{20, 80, 1.5, 80, 20, 12}}) {
    l.clear();
    l.draw_segment(V(c.ax, c.ay, c.wa), V(c.bx, c.by, c.wb), nullptr, fx{});
    const double reach = std::max(c.wa, c.wb) / 2 + 2;
    for (int y = 0; y < l.height(); ++y)
      for (int x = 0; x < l.width(); ++x) {
        if (x + 0.5 < std::min(c.ax, c.bx) - reach || x + 0.5 > std::max(c.ax, c.bx) + reach ||
            y + 0.5 < std::min(c.ay, c.by) - reach || y + 0.5 > std::max(c.ay, c.by) + reach) {
          assert_int_equal(alpha_at(l, x, y), 0);
          continue;
        }
        const double m = union_of_discs_distance(x + 0.5, y + 0.5, c.ax, c.ay, c.wa / 2, c.bx, c.by, c.wb / 2);
        const double expect = 255 * clamp01(0.5 - m);
        const int a = alpha_at(l, x, y);
        // Outside the shape m is the distance; inside it the true depth is at least -m.
        const bool ok = m >= 0 ? std::fabs(a - expect) <= 3 : a >= expect - 3;
        if (!ok) fail_msg("piece (%.1f,%.1f,w%.1f)-(%.1f,%.1f,w%.1f): pixel (%d,%d) alpha %d, expected %.1f", c.ax, c.ay, c.wa, c.bx, c.by, c.wb, x, y, a, expect);
      }
  }
}

void colour_is_interpolated_between_vertices(void**) {
  InkLayer l;
  l.resize(240, 80);
  l.draw_segment(V(20, 40.5, 6, 0xffff0000u), V(220, 40.5, 6, 0xff0000ffu), nullptr, fx{});
  for (int x = 30; x < 210; ++x) {
    const double t = (x + 0.5 - 20) / 200;
    const Rgba p = l.at(x, 40);
    assert_int_equal(p >> 24, 255);
    assert_true(std::fabs(channel(p, 16) - 255 * (1 - t)) <= 2);
    assert_int_equal(channel(p, 8), 0);
    assert_true(std::fabs(channel(p, 0) - 255 * t) <= 2);
  }
  // Alpha too, and the layer holds premultiplied colour.
  l.clear();
  l.draw_segment(V(20, 40.5, 6, 0xff40c0ffu), V(220, 40.5, 6, 0x3340c0ffu), nullptr, fx{});
  for (int x = 30; x < 210; ++x) {
    const double t = (x + 0.5 - 20) / 200;
    const double a = 255 + (0x33 - 255) * t;
    const Rgba p = l.at(x, 40);
    if (std::fabs(double(p >> 24) - a) > 2) fail_msg("column %d alpha %u, expected %.1f", x, p >> 24, a);
    assert_true(std::fabs(channel(p, 16) - 0x40 * a / 255) <= 2);
    assert_true(std::fabs(channel(p, 8) - 0xc0 * a / 255) <= 2);
    assert_true(std::fabs(channel(p, 0) - 0xff * a / 255) <= 2);
  }
}

void depth_test_hides_ink_behind_the_surface(void**) {
  constexpr int W = 240, H = 60;
  InkLayer l;
  l.resize(W, H);
  std::vector<int32_t> depth(W * H, to_fx(10).raw);
  const fx tol = to_fx(0.5);
  auto count_inked = [&] {
    int n = 0;
    for (int i = 0; i < W * H; ++i) n += (l.pixels()[i] >> 24) != 0;
    return n;
  };

  // Behind the surface by more than the tolerance: hidden, nothing touched.
  l.clear();
  assert_true(l.draw_segment(V(20, 30, 6, 0xff000000u, 12), V(220, 30, 6, 0xff000000u, 12), depth.data(), tol).empty());
  assert_int_equal(count_inked(), 0);
  // Behind, but within the tolerance: drawn. In front: drawn.
  for (const double d : {10.4, 10.0, 5.0}) {
    l.clear();
    assert_false(l.draw_segment(V(20, 30, 6, 0xff000000u, d), V(220, 30, 6, 0xff000000u, d), depth.data(), tol).empty());
    assert_int_equal(alpha_at(l, 120, 30), 255);
  }
  // No surface: strokes live on the object, so nothing is drawn there.
  std::vector<int32_t> none(W * H, INT32_MAX);
  l.clear();
  assert_true(l.draw_segment(V(20, 30, 6, 0xff000000u, 10), V(220, 30, 6, 0xff000000u, 10), none.data(), tol).empty());
  // Without a depth buffer there is no test.
  l.clear();
  assert_false(l.draw_segment(V(20, 30, 6, 0xff000000u, 12), V(220, 30, 6, 0xff000000u, 12), nullptr, tol).empty());

  // A nearer object on the left half, empty background below row 32: only the rest is inked.
  std::vector<int32_t> mixed(W * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) mixed[y * W + x] = y >= 32 ? INT32_MAX : (x < 120 ? to_fx(3).raw : to_fx(10).raw);
  l.clear();
  l.draw_segment(V(20, 30, 8, 0xff000000u, 10), V(220, 30, 8, 0xff000000u, 10), mixed.data(), tol);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const bool visible = y < 32 && x >= 120;
      if (!visible) assert_int_equal(alpha_at(l, x, y), 0);
    }
  assert_int_equal(alpha_at(l, 150, 30), 255);

  // The ink depth is interpolated: from 9 to 11 over a flat surface at 10 it goes behind at
  // depth 10.25, i.e. at x = 20 + 200 * 0.625 = 145.
  l.clear();
  l.draw_segment(V(20, 30, 4, 0xff000000u, 9), V(220, 30, 4, 0xff000000u, 11), depth.data(), to_fx(0.25));
  for (int x = 25; x < 215; ++x) {
    if (x + 0.5 < 144) assert_int_equal(alpha_at(l, x, 30), 255);
    if (x + 0.5 > 146) assert_int_equal(alpha_at(l, x, 30), 0);
  }
}

void touched_rect_is_tight_and_holds_every_change(void**) {
  InkLayer l;
  l.resize(96, 72);
  Lcg rng(12345);
  std::vector<int32_t> depth(96 * 72);
  for (int y = 0; y < 72; ++y)
    for (int x = 0; x < 96; ++x) depth[y * 96 + x] = (x + y) % 7 == 0 ? INT32_MAX : to_fx(5 + 0.05 * x).raw;
  int nonempty = 0;
  for (int i = 0; i < 600; ++i) {
    const auto before = snapshot(l);
    const InkVertex a = V(rng.uniform(-30, 126), rng.uniform(-30, 102), rng.uniform(0, 12), rng.next() << 1 ^ rng.next(),
                          rng.uniform(4, 11));
    const bool chain = rng.range(0, 2) == 0;
    const InkVertex b = chain ? V(a.x.raw / 65536.0 + rng.uniform(-4, 4), a.y.raw / 65536.0 + rng.uniform(-4, 4),
                                  rng.uniform(0, 12), rng.next(), rng.uniform(4, 11))
                              : V(rng.uniform(-30, 126), rng.uniform(-30, 102), rng.uniform(0, 12), rng.next(), rng.uniform(4, 11));
    if (rng.range(0, 9) == 0) l.begin_stroke();
    const int mode = rng.range(0, 5);
    const Rect r = mode == 0 ? l.erase_segment(a, b)
                             : l.draw_segment(a, b, mode == 1 ? depth.data() : nullptr, to_fx(rng.uniform(0, 2)));
    const Rect box = changed_box(before, l);
    if (box.empty()) {
      assert_true(r.empty());
      continue;
    }
    ++nonempty;
    assert_true(r.x0 >= 0 && r.y0 >= 0 && r.x1 <= 96 && r.y1 <= 72);
    if (!contains(r, box)) fail_msg("segment %d: rect [%d,%d)x[%d,%d) misses changes in [%d,%d)x[%d,%d)", i, r.x0, r.x1, r.y0, r.y1, box.x0, box.x1, box.y0, box.y1);
    assert_true(box.x0 - r.x0 <= 2 && box.y0 - r.y0 <= 2 && r.x1 - box.x1 <= 2 && r.y1 - box.y1 <= 2);
  }
  assert_true(nonempty > 300);
}

// The points of a real recorded pen stroke where the tip touches, mapped onto a layer.
std::vector<furrow_test::EvemuPenPoint> load_evemu_stroke(const std::string& path, double max_x, double max_y, double max_p,
                                                          int w, int h) {
  std::vector<furrow_test::EvemuPenPoint> all, touching;
  std::string error;
  if (!furrow_test::evemu_pen_points(path, max_x, max_y, max_p, w, h, all, error)) fail_msg("%s", error.c_str());
  for (const auto& p : all)
    if (p.touching) touching.push_back(p);
  return touching;
}

void joints_of_one_stroke_do_not_darken(void**) {
  constexpr int W = 200, H = 120;
  InkLayer single, pieces;
  single.resize(W, H);
  pieces.resize(W, H);
  const Rgba half = 0x80204060u;
  // Collinear pieces lay the same ink as one segment.
  single.draw_segment(V(10.3, 20.2, 5, half), V(190.3, 80.2, 5, half), nullptr, fx{});
  const int n = 70;
  for (int i = 0; i < n; ++i) {
    const double t0 = double(i) / n, t1 = double(i + 1) / n;
    pieces.draw_segment(V(10.3 + 180 * t0, 20.2 + 60 * t0, 5, half), V(10.3 + 180 * t1, 20.2 + 60 * t1, 5, half), nullptr, fx{});
  }
  const int diff = max_channel_difference(single, pieces);
  if (diff > 2) fail_msg("polyline differs from the single segment by %d", diff);

  // A tight zigzag and a curl: every pixel keeps at most the stroke's alpha, and the path
  // itself is fully inked (no holes at joints).
  pieces.clear();
  double px = 20, py = 60;
  for (int i = 1; i <= 300; ++i) {
    const double a = i * 0.21;
    const double x = 20 + i * 0.5 + 6 * std::cos(a * 3), y = 60 + 25 * std::sin(a);
    pieces.draw_segment(V(px, py, 6, half), V(x, y, 6, half), nullptr, fx{});
    const int cx = int(x), cy = int(y);
    assert_true(alpha_at(pieces, cx, cy) >= 0x80 - 1);
    px = x, py = y;
  }
  for (int i = 0; i < W * H; ++i) assert_true(int(pieces.pixels()[i] >> 24) <= 0x80 + 1);
}

void joints_of_a_real_pen_stroke_do_not_darken(void**) {
  constexpr int W = 480, H = 300;
  const auto pts = load_evemu_stroke(std::string(FURROW_SHARED_DATA) + "/evemu/Wacom_Intuos4_6x9.stylus-drag.events", 44704,
                                     27940, 2047, W, H);
  assert_true(pts.size() > 50);
  InkLayer l;
  l.resize(W, H);
  const Rgba ink = 0xa0103070u;
  for (size_t i = 1; i < pts.size(); ++i) {
    const double w0 = 2 + 6 * pts[i - 1].pressure, w1 = 2 + 6 * pts[i].pressure;
    l.draw_segment(V(pts[i - 1].x, pts[i - 1].y, w0, ink), V(pts[i].x, pts[i].y, w1, ink), nullptr, fx{});
  }
  for (int i = 0; i < W * H; ++i) assert_true(int(l.pixels()[i] >> 24) <= 0xa0 + 1);
  // No gaps: the pixel under every sample is inked (radius >= 1 px covers its centre >= 79%).
  for (const auto& p : pts) assert_true(alpha_at(l, int(p.x), int(p.y)) >= int(0xa0 * 0.78));
}

void separate_strokes_layer_over_each_other(void**) {
  InkLayer l;
  l.resize(100, 100);
  const Rgba half = 0x80000000u;
  l.draw_segment(V(10, 50.5, 6, half), V(90, 50.5, 6, half), nullptr, fx{});
  l.begin_stroke();
  l.draw_segment(V(50.5, 10, 6, half), V(50.5, 90, 6, half), nullptr, fx{});
  // The crossing holds two layers: 1 - (1 - 1/2)^2 = 3/4.
  assert_true(std::abs(alpha_at(l, 50, 50) - 192) <= 2);
  // A segment that starts elsewhere begins a new stroke by itself.
  l.draw_segment(V(10, 30.5, 6, half), V(90, 30.5, 6, half), nullptr, fx{});
  assert_true(std::abs(alpha_at(l, 50, 30) - 192) <= 2);
  // A new colour ends where the last stroke ended, after begin_stroke: it shows on top.
  l.clear();
  l.draw_segment(V(10, 50.5, 8, 0xff0000ffu), V(50, 50.5, 8, 0xff0000ffu), nullptr, fx{});
  l.begin_stroke();
  l.draw_segment(V(50, 50.5, 8, 0xffff0000u), V(50, 50.5, 8, 0xffff0000u), nullptr, fx{});
  assert_int_equal(l.at(50, 50), 0xffff0000u);
  assert_int_equal(l.at(40, 50), 0xff0000ffu);
}

// Stroke serials are 24 bits; after they wrap, a new stroke must not be taken for an old one.
void stroke_serials_wrap_safely(void**) {
  InkLayer l;
  l.resize(40, 40);
  const Rgba half = 0x80000000u;
  l.draw_segment(V(5, 20.5, 6, half), V(35, 20.5, 6, half), nullptr, fx{});
  assert_true(std::abs(alpha_at(l, 20, 20) - 128) <= 1);
  // Empty strokes elsewhere take serials 2 .. 2^24 - 1, so the next stroke is the first after
  // the wrap and would get serial 1 again, the serial of the first stroke.
  for (uint32_t i = 0; i < (1u << 24) - 2; ++i) {
    l.begin_stroke();
    l.draw_segment(V(1, 1, 0), V(2, 2, 0), nullptr, fx{});
  }
  l.begin_stroke();
  l.draw_segment(V(20.5, 5, 6, half), V(20.5, 35, 6, half), nullptr, fx{});
  assert_true(std::abs(alpha_at(l, 20, 20) - 192) <= 2);
}

void clipping_never_writes_out_of_bounds(void**) {
  constexpr int W = 64, H = 48;
  InkLayer l;
  l.resize(W, H);
  // Wholly off the layer.
  assert_true(l.draw_segment(V(-100, -100, 4), V(-50, -20, 4), nullptr, fx{}).empty());
  assert_true(l.draw_segment(V(70, 10, 4), V(300, 10, 4), nullptr, fx{}).empty());
  // Partly off.
  Rect r = l.draw_segment(V(-20, 10, 4), V(30, 10, 4), nullptr, fx{});
  assert_int_equal(r.x0, 0);
  assert_int_equal(r.x1, 32);  // the cap reaches x = 32; pixel 31's centre is 1.58 px from its end
  r = l.draw_segment(V(60, 40, 10), V(100, 80, 10), nullptr, fx{});
  assert_int_equal(r.x1, W);
  assert_int_equal(r.y1, H);

  // Far ends do not change the pixels: a line through the layer from +-30000 px equals the
  // same line drawn between points just outside it.
  InkLayer near_ends;
  near_ends.resize(W, H);
  for (const double slope : {0.0, 1.0, 0.37}) {
    l.clear();
    near_ends.clear();
    auto y_at = [&](double x) { return 5.3 + slope * x; };
    l.draw_segment(V(-30000, y_at(-30000), 3), V(30000, y_at(30000), 3), nullptr, fx{});
    near_ends.draw_segment(V(-10, y_at(-10), 3), V(W + 10, y_at(W + 10), 3), nullptr, fx{});
    const int diff = max_channel_difference(l, near_ends);
    if (diff > 2) fail_msg("slope %.2f: far ends change pixels by %d", slope, diff);
  }

  // A huge width covers everything.
  l.clear();
  const InkVertex huge{to_fx(32), to_fx(24), fx{}, fx::max(), 0xff000000u};
  r = l.draw_segment(huge, huge, nullptr, fx{});
  assert_true(r == (Rect{0, 0, W, H}));
  for (int i = 0; i < W * H; ++i) assert_int_equal(l.pixels()[i], 0xff000000u);

  // Extreme raw values everywhere: never out of bounds (checked by ASan in CI), the rect stays
  // on the layer and holds every change.
  const int32_t extremes[] = {INT32_MIN, -INT32_MAX, -(1 << 30), -1, 0, 1, 1 << 22, INT32_MAX};
  Lcg rng(99);
  for (int i = 0; i < 3000; ++i) {
    auto pick = [&] { return rng.range(0, 3) == 0 ? extremes[rng.range(0, 7)] : int32_t(rng.next() << 1 ^ rng.next()); };
    InkVertex a{fx::from_raw(pick()), fx::from_raw(pick()), fx::from_raw(pick()), fx::from_raw(pick()), rng.next()};
    InkVertex b{fx::from_raw(pick()), fx::from_raw(pick()), fx::from_raw(pick()), fx::from_raw(pick()), rng.next()};
    if (i % 3 == 0) b = InkVertex{to_fx(rng.uniform(-20, 84)), to_fx(rng.uniform(-20, 68)), a.depth, to_fx(rng.uniform(0, 20)), b.color};
    const auto before = snapshot(l);
    r = (i % 5 == 0) ? l.erase_segment(a, b) : l.draw_segment(a, b, nullptr, fx::from_raw(pick()));
    assert_true(r.empty() || (r.x0 >= 0 && r.y0 >= 0 && r.x1 <= W && r.y1 <= H));
    assert_true(contains(r, changed_box(before, l)));
  }
}

void eraser_removes_ink_with_soft_edges(void**) {
  constexpr int W = 120, H = 80;
  InkLayer l;
  l.resize(W, H);
  // Erasing nothing touches nothing.
  assert_true(l.erase_segment(V(10, 10, 8), V(100, 70, 8)).empty());

  l.draw_segment(V(10, 40, 12, 0xff3366ccu), V(110, 40, 12, 0xff3366ccu), nullptr, fx{});
  const auto before = snapshot(l);
  const Rect r = l.erase_segment(V(60.3, 20, 6), V(60.3, 60, 6));
  assert_true(contains(r, changed_box(before, l)));
  for (int y = 36; y < 44; ++y)
    for (int x = 40; x < 80; ++x) {
      const double cover = model_coverage(std::fabs(x + 0.5 - 60.3), 6);
      const double expect = 255 * (1 - cover);
      if (std::fabs(alpha_at(l, x, y) - expect) > 2) fail_msg("pixel (%d,%d) alpha %d after erasing, expected %.1f", x, y, alpha_at(l, x, y), expect);
      if (cover == 0) assert_int_equal(l.at(x, y), before[y * W + x]);
    }
  assert_true(alpha_at(l, 57, 40) > 0 && alpha_at(l, 57, 40) < 255);  // the soft edge

  // The eraser's joints do not erase more than one pass.
  InkLayer one, many;
  one.resize(W, H);
  many.resize(W, H);
  for (InkLayer* x : {&one, &many}) x->draw_segment(V(5, 40, 30, 0xc0806040u), V(115, 40, 30, 0xc0806040u), nullptr, fx{});
  one.erase_segment(V(20.2, 20.7, 7), V(100.2, 59.1, 7));
  for (int i = 0; i < 50; ++i) {
    const double t0 = i / 50.0, t1 = (i + 1) / 50.0;
    many.erase_segment(V(20.2 + 80 * t0, 20.7 + 38.4 * t0, 7), V(20.2 + 80 * t1, 20.7 + 38.4 * t1, 7));
  }
  assert_true(max_channel_difference(one, many) <= 2);

  // Ink drawn after erasing comes back in full.
  l.draw_segment(V(60.3, 40, 4), V(60.3, 40, 4), nullptr, fx{});
  assert_int_equal(l.at(60, 40), 0xff000000u);
}

// --- dirty rectangles -------------------------------------------------------------------------

bool overlap(const Rect& a, const Rect& b) { return !rect_intersection(a, b).empty(); }

void dirty_rects_merge_touching_and_cascade(void**) {
  DirtyRects d;
  d.add({0, 0, 10, 10});
  d.add({10, 0, 20, 10});  // shares an edge
  assert_int_equal(d.size(), 1);
  assert_true(d[0] == (Rect{0, 0, 20, 10}));

  d.clear();
  d.add({0, 0, 10, 10});
  d.add({10, 10, 20, 20});  // a corner only
  assert_int_equal(d.size(), 2);
  assert_int_equal(d.area(), 200);

  // The new rectangle overlaps only A; A + new then overlaps B.
  d.clear();
  d.add({0, 0, 10, 10});
  d.add({11, 0, 20, 3});
  d.add({5, 5, 12, 12});
  assert_int_equal(d.size(), 1);
  assert_true(d[0] == (Rect{0, 0, 20, 12}));

  // Empty rectangles are ignored; add_all holds the whole frame.
  d.clear();
  d.add({5, 5, 5, 9});
  d.add({9, 9, 3, 3});
  assert_int_equal(d.size(), 0);
  d.add({1, 1, 2, 2});
  d.add_all(640, 480);
  assert_int_equal(d.size(), 1);
  assert_int_equal(d.area(), 640 * 480);
}

void dirty_rects_when_full_merge_the_cheapest_pair(void**) {
  DirtyRects d;
  std::vector<Rect> grid;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 8; ++i) grid.push_back({100 * i, 100 * j, 100 * i + 10, 100 * j + 10});
  for (const Rect& r : grid) d.add(r);
  assert_int_equal(d.size(), DirtyRects::capacity);
  // One more, one pixel right of the square at (300, 200): that pair wastes 10 pixels.
  d.add({311, 200, 321, 210});
  assert_int_equal(d.size(), DirtyRects::capacity);
  int found_merged = 0, found_untouched = 0;
  for (const Rect& r : d) {
    found_merged += r == (Rect{300, 200, 321, 210});
    for (const Rect& g : grid) found_untouched += r == g;
  }
  assert_int_equal(found_merged, 1);
  assert_int_equal(found_untouched, DirtyRects::capacity - 1);
}

void dirty_rects_invariants_against_brute_force(void**) {
  constexpr int S = 256;
  std::vector<uint8_t> added(S * S), held(S * S);
  DirtyRects d;
  Lcg rng(2024);
  int checks = 0;
  for (int i = 0; i < 6000; ++i) {
    if (rng.range(0, 400) == 0) {
      d.clear();
      std::fill(added.begin(), added.end(), 0);
    }
    const int w = rng.range(0, 1) ? rng.range(1, 12) : rng.range(1, 60);
    const int h = rng.range(0, 1) ? rng.range(1, 12) : rng.range(1, 60);
    const int x = rng.range(0, S - w), y = rng.range(0, S - h);
    const Rect r{x, y, x + w, y + h};
    d.add(r);
    for (int yy = r.y0; yy < r.y1; ++yy)
      for (int xx = r.x0; xx < r.x1; ++xx) added[yy * S + xx] = 1;

    assert_true(d.size() >= 1 && d.size() <= DirtyRects::capacity);
    for (int a = 0; a < d.size(); ++a)
      for (int b = a + 1; b < d.size(); ++b)
        if (overlap(d[a], d[b])) fail_msg("after %d adds rects %d and %d overlap", i + 1, a, b);
    if (i % 20 == 0) {
      ++checks;
      std::fill(held.begin(), held.end(), 0);
      int64_t painted = 0;
      for (const Rect& h2 : d) {
        assert_true(h2.x0 >= 0 && h2.y0 >= 0 && h2.x1 <= S && h2.y1 <= S);
        for (int yy = h2.y0; yy < h2.y1; ++yy)
          for (int xx = h2.x0; xx < h2.x1; ++xx) painted += held[yy * S + xx] == 0, held[yy * S + xx] = 1;
      }
      assert_int_equal(painted, d.area());  // disjoint, so the areas add up to the union
      for (int p = 0; p < S * S; ++p)
        if (added[p] && !held[p]) fail_msg("after %d adds pixel (%d,%d) was added but is not covered", i + 1, p % S, p / S);
    }
  }
  assert_true(checks > 100);
}

void rect_union_and_intersection(void**) {
  assert_true(rect_union({0, 0, 2, 2}, {5, 6, 7, 9}) == (Rect{0, 0, 7, 9}));
  assert_true(rect_union({}, {5, 6, 7, 9}) == (Rect{5, 6, 7, 9}));
  assert_true(rect_union({5, 6, 7, 9}, {3, 3, 3, 8}) == (Rect{5, 6, 7, 9}));
  assert_true(rect_intersection({0, 0, 5, 5}, {3, 2, 9, 9}) == (Rect{3, 2, 5, 5}));
  assert_true(rect_intersection({0, 0, 5, 5}, {5, 0, 9, 9}).empty());
}

// --- composite ----------------------------------------------------------------------------------

void composite_writes_only_inside_the_rect(void**) {
  constexpr int W = 80, H = 60;
  InkLayer l;
  l.resize(W, H);
  Lcg rng(7);
  for (int i = 0; i < 40; ++i)
    l.draw_segment(V(rng.uniform(0, W), rng.uniform(0, H), rng.uniform(1, 9), rng.next()),
                   V(rng.uniform(0, W), rng.uniform(0, H), rng.uniform(1, 9), rng.next()), nullptr, fx{});
  std::vector<uint32_t> bg(W * H), frame(W * H);
  for (auto& p : bg) p = 0xff000000u | (rng.next() & 0xffffffu);
  int translucent = 0;
  for (int i = 0; i < W * H; ++i) translucent += (l.pixels()[i] >> 24) > 0 && (l.pixels()[i] >> 24) < 255;
  assert_true(translucent > 100);

  const uint32_t sentinel = 0x12345678u;
  for (const Rect r : {Rect{10, 5, 50, 30}, Rect{-10, -10, 20, 20}, Rect{70, 50, 500, 500}, Rect{200, 200, 300, 300}, Rect{0, 0, W, H}}) {
    std::fill(frame.begin(), frame.end(), sentinel);
    composite(bg.data(), l, frame.data(), r);
    const Rect inside = rect_intersection(r, {0, 0, W, H});
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const uint32_t got = frame[y * W + x];
        if (x < inside.x0 || x >= inside.x1 || y < inside.y0 || y >= inside.y1) {
          assert_int_equal(got, sentinel);
          continue;
        }
        const Rgba ink = l.at(x, y);
        const double a = (ink >> 24) / 255.0;
        for (int s = 0; s < 32; s += 8) {
          const double expect = channel(ink, s) + channel(bg[y * W + x], s) * (1 - a);
          if (std::fabs(channel(got, s) - expect) > 1) fail_msg("pixel (%d,%d) shift %d: %d, expected %.2f", x, y, s, channel(got, s), expect);
        }
      }
  }
}

}  // namespace

int main() {
  const CMUnitTest tests[] = {
      cmocka_unit_test(horizontal_segment_coverage),
      cmocka_unit_test(oblique_segment_coverage),
      cmocka_unit_test(thin_lines_fade_instead_of_vanishing),
      cmocka_unit_test(width_crossing_a_pixel_is_laid_far_piece_first),
      cmocka_unit_test(width_is_interpolated_between_vertices),
      cmocka_unit_test(tapered_piece_is_the_hull_of_its_end_discs),
      cmocka_unit_test(colour_is_interpolated_between_vertices),
      cmocka_unit_test(depth_test_hides_ink_behind_the_surface),
      cmocka_unit_test(touched_rect_is_tight_and_holds_every_change),
      cmocka_unit_test(joints_of_one_stroke_do_not_darken),
      cmocka_unit_test(joints_of_a_real_pen_stroke_do_not_darken),
      cmocka_unit_test(separate_strokes_layer_over_each_other),
      cmocka_unit_test(stroke_serials_wrap_safely),
      cmocka_unit_test(clipping_never_writes_out_of_bounds),
      cmocka_unit_test(eraser_removes_ink_with_soft_edges),
      cmocka_unit_test(dirty_rects_merge_touching_and_cascade),
      cmocka_unit_test(dirty_rects_when_full_merge_the_cheapest_pair),
      cmocka_unit_test(dirty_rects_invariants_against_brute_force),
      cmocka_unit_test(rect_union_and_intersection),
      cmocka_unit_test(composite_writes_only_inside_the_rect),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
