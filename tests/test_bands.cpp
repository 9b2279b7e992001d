// Drawing a frame band by band, in memory bounded by a band: background rows rendered into a
// window of rows, ink laid on a window of a layer, and a banded canvas (strokes, an eraser, a
// path and hatched motifs) must give exactly the pixels of the whole-frame path, for windows
// aligned to the renderer's bands or not, and for the firmware's own scene at its own size.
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
#include "device/hatch/hatch.hpp"
#include "device/lsystem/lsystem.hpp"
#include "firmware/scene.hpp"
#include "tests/support/splitmix64.hpp"

using namespace furrow;

namespace {



template <typename T>
void expect_rows_equal(const std::vector<T>& whole, const std::vector<T>& window, int width, int per_pixel,
                       int row0, int rows, const char* what) {
  const size_t n = size_t(width) * size_t(per_pixel);
  for (int r = 0; r < rows; ++r)
    if (std::memcmp(whole.data() + size_t(row0 + r) * n, window.data() + size_t(r) * n, n * sizeof(T)) != 0)
      fail_msg("%s differs in row %d (window at row %d, %d rows)", what, row0 + r, row0, rows);
}

void surface_windows_match_the_whole_frame(void**) {
  constexpr int W = 150, H = 100;
  // Windows inside one render band, across two, at the top and the bottom, and one moved up
  // because it would leave the image.
  const int windows[][2] = {{0, 16}, {13, 5}, {37, 20}, {90, 10}, {96, 16}, {0, H}};
  for (const char* name : {"seashell", "csg"}) {
    const Field& field = *builtin_model(name);
    const Camera cam = Camera::framing(field, fx::from_int(30), fx::from_int(20), W, H);
    SurfaceBuffers whole;
    whole.resize(W, H);
    assert_true(render_rows(field, cam, whole, 0, H));
    for (const auto& w : windows) {
      SurfaceBuffers win;
      win.resize_rows(W, H, w[0], w[1]);
      assert_true(win.row0 + win.rows <= H && win.rows == (w[1] < H ? w[1] : H));
      assert_true(render_rows(field, cam, win, 0, H));
      expect_rows_equal(whole.depth, win.depth, W, 1, win.row0, win.rows, "depth");
      expect_rows_equal(whole.normal, win.normal, W, 3, win.row0, win.rows, "normal");
      expect_rows_equal(whole.shade, win.shade, W, 1, win.row0, win.rows, "shade");
      expect_rows_equal(whole.background, win.background, W, 1, win.row0, win.rows, "background");
      expect_rows_equal(whole.sheen, win.sheen, W, 1, win.row0, win.rows, "sheen");
      // The shaded picture made again from depth, shade and sheen (as a canvas makes it) is
      // the one the renderer wrote.
      std::vector<uint32_t> made(size_t(W) * size_t(win.rows));
      for (int y = win.row0; y < win.row0 + win.rows; ++y)
        win.background_row(y, 0, W, made.data() + size_t(y - win.row0) * W);
      expect_rows_equal(whole.background, made, W, 1, win.row0, win.rows, "background made again");
    }
    // The edge pass needs the neighbouring rows, so it refuses a window.
    SurfaceBuffers win;
    win.resize_rows(W, H, 20, 16);
    assert_false(antialias_rows(field, cam, win, 0, H));
  }
}

void ink_windows_match_the_whole_layer(void**) {
  constexpr int W = 120, H = 90;
  furrow_test::SplitMix64 rng{7};
  // In [lo, hi], the same numbers on every machine.
  auto in = [&](int32_t lo, int32_t hi) { return int32_t(lo + int64_t(rng.next() % uint64_t(int64_t(hi) - lo + 1))); };
  // A depth buffer with a hole, so the depth test both passes and fails.
  std::vector<int32_t> depth(size_t(W) * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) depth[size_t(y) * W + x] = (x - 60) * (x - 60) + (y - 45) * (y - 45) < 200 ? INT32_MAX : 4 << 16;
  struct Seg {
    InkVertex a, b;
    bool erase, begin;
  };
  std::vector<Seg> segs;
  auto random_vertex = [&] {
    // Mostly on the layer, some far off it; widths from a hair to very wide.
    const int32_t x = in(-40 * 65536, (W + 40) * 65536), y = in(-40 * 65536, (H + 40) * 65536);
    const int32_t width = rng.next() % 4 == 0 ? in(6000, 65535) : in(65536, 30 * 65536);
    return InkVertex{fx::from_raw(x), fx::from_raw(y), fx::from_raw(in(3 << 16, 5 << 16)), fx::from_raw(width),
                     uint32_t(rng.next() & 0xffffff) | (uint32_t(in(40, 255)) << 24)};
  };
  InkVertex at = random_vertex();
  for (int i = 0; i < 300; ++i) {
    const bool joined = rng.next() % 3 != 0;
    const InkVertex a = joined ? at : random_vertex();
    at = random_vertex();
    segs.push_back({a, at, rng.next() % 7 == 0, rng.next() % 11 == 0});
  }
  auto lay = [&](InkLayer& layer, const int32_t* d) {
    for (const Seg& s : segs) {
      if (s.begin) layer.begin_stroke();
      if (s.erase) layer.erase_segment(s.a, s.b);
      else layer.draw_segment(s.a, s.b, d, fx::ratio(1, 2));
    }
  };
  InkLayer whole;
  whole.resize(W, H);
  lay(whole, depth.data());
  int inked = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) inked += whole.at(x, y) != 0;
  assert_true(inked > W * H / 4);  // the segments really cover the layer
  const int windows[][2] = {{0, 1}, {0, 16}, {7, 9}, {44, 16}, {80, 16}, {89, 1}};
  for (const auto& w : windows) {
    InkLayer win;
    win.resize_rows(W, H, w[0], w[1]);
    lay(win, depth.data() + size_t(win.row0()) * W);
    for (int y = win.row0(); y < win.row0() + win.rows(); ++y)
      for (int x = 0; x < W; ++x)
        if (win.at(x, y) != whole.at(x, y))
          fail_msg("ink pixel (%d, %d) is %08x in a window at row %d, %08x on the whole layer", x, y, win.at(x, y),
                   win.row0(), whole.at(x, y));
    // Compositing a window writes the window's rows as the whole frame has them.
    std::vector<uint32_t> bg(size_t(W) * win.rows(), 0xffe0d8c8u), frame(bg.size(), 0);
    composite(bg.data(), win, frame.data(), Rect{0, 0, W, H});
    for (int y = win.row0(); y < win.row0() + win.rows(); ++y)
      for (int x = 0; x < W; ++x) {
        const uint32_t p = whole.at(x, y), a = p >> 24;
        if (a == 0) assert_true(frame[win.index(x, y)] == 0xffe0d8c8u);
        if (a == 255) assert_true(frame[win.index(x, y)] == p);
      }
  }
}

void stroke(Canvas& c, int x0, int y0, int x1, int y1, int steps, const PenStyle& style) {
  c.stroke_begin(style);
  for (int i = 0; i <= steps; ++i)
    c.stroke_to(fx::ratio(int64_t(x0) * (steps - i) + int64_t(x1) * i, steps),
                fx::ratio(int64_t(y0) * (steps - i) + int64_t(y1) * i, steps), fx::ratio(1 + i % 4, 4));
  c.stroke_end();
}

// Strokes (one leaving the object, one erasing across the others), a turtle-like path and
// hatched motifs toned by the light, on any canvas.
void draw_mixed(Canvas& c) {
  const int W = c.width(), H = c.height();
  PenStyle pen;
  stroke(c, W / 4, H / 2, W * 3 / 4, H * 2 / 5, 30, pen);
  pen.color = 0xc0a03010u;
  pen.max_width = fx::from_int(7);
  stroke(c, W / 2, H / 5, W / 2 + 10, H * 9 / 10, 40, pen);  // runs off the object at the bottom
  stroke(c, -20, H / 3, W + 20, H / 3 + 5, 25, pen);         // starts and ends off the frame
  // A stroke that starts where the last one ended is still a stroke of its own (it darkens
  // the ink under its first dot), which only the recorded stroke starts tell.
  stroke(c, W / 4, H * 2 / 3, W / 2, H * 2 / 3, 10, pen);
  stroke(c, W / 2, H * 2 / 3, W * 3 / 5, H * 3 / 4, 10, pen);
  PenStyle rubber;
  rubber.eraser = true;
  rubber.min_width = fx::from_int(4);
  rubber.max_width = fx::from_int(8);
  stroke(c, W / 3, H * 3 / 5, W * 2 / 3, H * 3 / 5, 20, rubber);
  vec3 p, n;
  if (c.pick(fx::from_int(W / 2), fx::from_int(H / 2), p, n)) {
    c.path_begin(PenStyle{});
    c.path_to(p, n, false, fx::ratio(1, 2));
    for (int i = 1; i <= 20; ++i) {
      vec3 q, m;
      if (c.pick(fx::from_int(W / 2 + 2 * i), fx::from_int(H / 2 - i), q, m)) c.path_to(q, m, i % 7 != 0, fx::ratio(1, 2));
    }
    c.flush();
  }
  LSystem l;
  assert_false(bool(builtin_lsystem("gosper", l)));
  HatchParams hp;
  hp.count = 6;
  hp.order = 2;
  hp.seed = 9;
  hp.tone_source = ToneSource::light;
  hp.motif_size = fx::ratio(1, 5);
  hp.turtle.max_substep = fx::ratio(1, 48);
  HatchPainter painter(c, l, hp);
  while (!painter.finished()) painter.run(400);
  assert_true(painter.progress().motifs_done >= 3);
}

void banded_canvas_matches_the_whole_frame(void**) {
  constexpr int W = 200, H = 150;
  const Field& field = *builtin_model("seashell");
  const Camera cam = Camera::framing(field, fx::from_int(30), fx::from_int(20), W, H);
  Canvas whole(field, cam);
  whole.render_background_rows(0, H);
  whole.finish_background();
  draw_mixed(whole);
  FrameHash whole_hash;
  whole_hash.add(whole.framebuffer(), size_t(W) * H);
  // Bands of the renderer's size, of an odd size (the last one moved up to stay whole), and one row.
  for (int band_rows : {16, 7, 1}) {
    CanvasLimits limits;
    limits.band_rows = band_rows;
    limits.max_ink_steps = 20000;
    Canvas banded(field, cam, limits);
    assert_true(banded.banded());
    assert_int_equal(banded.band_count(), (H + band_rows - 1) / band_rows);
    draw_mixed(banded);
    assert_int_equal(banded.ink_steps_dropped(), 0);
    assert_true(banded.skeleton_size() == whole.skeleton_size());
    assert_true(banded.object_box() == whole.object_box());
    FrameHash hash;
    int rows_seen = 0;
    for (int band = 0; band < banded.band_count(); ++band) {
      const Rect rows = banded.render_band(band);
      assert_int_equal(rows.y0, band * band_rows);
      for (int y = rows.y0; y < rows.y1; ++y, ++rows_seen) {
        if (std::memcmp(banded.frame_row(y), whole.frame_row(y), sizeof(uint32_t) * W) != 0)
          fail_msg("row %d differs with bands of %d rows", y, band_rows);
        hash.add(banded.frame_row(y), W);
      }
    }
    assert_int_equal(rows_seen, H);
    assert_true(hash.value() == whole_hash.value());
  }
  // The ink really shows: the frame is not the bare background.
  FrameHash background;
  std::vector<uint32_t> row(W);
  for (int y = 0; y < H; ++y) {
    whole.surface().background_row(y, 0, W, row.data());
    background.add(row.data(), size_t(W));
  }
  assert_true(background.value() != whole_hash.value());
}

void banded_canvas_counts_the_steps_it_drops(void**) {
  const Field& field = *builtin_model("sphere");
  const Camera cam = Camera::framing(field, fx::from_int(30), fx::from_int(20), 120, 90);
  CanvasLimits limits;
  limits.band_rows = 16;
  limits.max_ink_steps = 10;
  Canvas c(field, cam, limits);
  stroke(c, 30, 45, 90, 45, 30, PenStyle{});
  assert_true(c.ink_steps_dropped() > 0);
  c.clear_ink();
  assert_int_equal(c.ink_steps_dropped(), 0);
}

void firmware_scene_is_the_same_in_bands(void**) {
  using namespace furrow::firmware;
  const Camera cam = scene_camera(scene_width, scene_height);
  Canvas whole(scene_field(), cam, scene_limits(0));
  whole.render_background_rows(0, scene_height);
  whole.finish_background();
  draw_scene(whole);
  Canvas banded(scene_field(), cam, scene_limits(scene_band_rows));
  draw_scene(banded);
  assert_int_equal(banded.ink_steps_dropped(), 0);
  assert_true(finish_frame(banded) == finish_frame(whole));
}

void frame_hash_is_incremental_and_byte_order_fixed(void**) {
  // FNV-1a 64 of the bytes 04 03 02 01 (the pixel 0x01020304, little-endian), computed by hand.
  uint64_t h = 0xcbf29ce484222325ull;
  for (uint8_t b : {0x04, 0x03, 0x02, 0x01}) h = (h ^ b) * 0x100000001b3ull;
  const uint32_t px[3] = {0x01020304u, 0xff00ff00u, 0x12345678u};
  FrameHash one;
  one.add(px, 1);
  assert_true(one.value() == h);
  FrameHash all, parts;
  all.add(px, 3);
  parts.add(px, 2);
  parts.add(px + 2, 1);
  assert_true(all.value() == parts.value());
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(surface_windows_match_the_whole_frame),
      cmocka_unit_test(ink_windows_match_the_whole_layer),
      cmocka_unit_test(banded_canvas_matches_the_whole_frame),
      cmocka_unit_test(banded_canvas_counts_the_steps_it_drops),
      cmocka_unit_test(firmware_scene_is_the_same_in_bands),
      cmocka_unit_test(frame_hash_is_incremental_and_byte_order_fixed),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
