// The SDL display on the headless drivers (dummy and offscreen; no screen needed): only the
// dirty rectangles reach the texture, from the right place in the frame, the dirty list is
// cleared, and the counters add up. The texture is read back through the renderer.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "host/display/display.hpp"

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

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

constexpr int W = 67, H = 41;  // odd sizes catch pitch mistakes

std::unique_ptr<Display> open_headless(const char* driver, bool full_frame = false) {
  setenv("SDL_VIDEODRIVER", driver, 1);
  DisplayOptions o;
  o.fullscreen = true;  // ignored headless
  o.window_width = W;
  o.window_height = H;
  o.full_frame_upload = full_frame;
  std::string error;
  std::unique_ptr<Display> d = Display::open(o, error);
  if (!d) fail_msg("open on %s: %s", driver, error.c_str());
  assert_true(d->headless());
  assert_string_equal(d->driver().c_str(), driver);
  if (!d->create_frame(W, H, error)) fail_msg("frame: %s", error.c_str());
  return d;
}

std::vector<uint32_t> filled(uint32_t seed) {
  std::vector<uint32_t> f(size_t(W) * H);
  uint32_t s = seed;
  for (uint32_t& p : f) {
    s = s * 1664525u + 1013904223u;
    p = 0xff000000u | (s >> 8);
  }
  return f;
}

std::vector<uint32_t> shown(Display& d) {
  std::vector<uint32_t> out;
  std::string error;
  if (!d.read_back(out, error)) fail_msg("read back: %s", error.c_str());
  return out;
}

bool inside(const Rect& r, int x, int y) { return x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1; }

void only_dirty_rectangles_are_uploaded(const char* driver) {
  std::unique_ptr<Display> d = open_headless(driver);
  const std::vector<uint32_t> first = filled(1);
  DirtyRects dirty;
  dirty.add_all(W, H);
  d->upload(first.data(), dirty);
  assert_int_equal(dirty.size(), 0);
  assert_true(d->needs_present());
  assert_true(shown(*d) == first);

  // Change every pixel of the frame but mark only two rectangles (one reaching past the
  // frame's corner) dirty: the picture shows the new pixels there and the old ones elsewhere.
  const std::vector<uint32_t> second = filled(2);
  const Rect a{3, 5, 20, 11}, b{50, 30, 80, 60};
  dirty.add(a);
  dirty.add(b);
  d->upload(second.data(), dirty);
  assert_int_equal(dirty.size(), 0);
  const std::vector<uint32_t> now = shown(*d);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x;
      const bool fresh = inside(a, x, y) || inside(b, x, y);
      if (now[i] != (fresh ? second[i] : first[i])) fail_msg("%s: pixel %d,%d wrong", driver, x, y);
    }

  const DisplayStats& s = d->stats();
  const uint64_t frame = uint64_t(W) * H * 4;
  const uint64_t b_clipped = uint64_t(W - 50) * (H - 30);
  assert_int_equal(s.frames_with_upload, 2);
  assert_int_equal(s.rects_uploaded, 3);
  assert_int_equal(s.bytes_uploaded, frame + 4 * (17 * 6 + b_clipped));
  assert_int_equal(s.full_frame_bytes, 2 * frame);
  assert_int_equal(s.max_bytes_in_frame, frame);

  // Nothing dirty: nothing uploaded.
  d->present();
  assert_false(d->needs_present());
  d->upload(second.data(), dirty);
  assert_int_equal(d->stats().frames_with_upload, 2);
  assert_false(d->needs_present());
  assert_int_equal(d->stats().frames_presented, 1);
}

void dirty_rectangles_dummy(void**) { only_dirty_rectangles_are_uploaded("dummy"); }
// SDL's offscreen driver loads Mesa for EGL, and Mesa leaks at exit: under the leak checker,
// allocations made while this test runs are not counted.
void dirty_rectangles_offscreen(void**) {
#if defined(__SANITIZE_ADDRESS__)
  __lsan_disable();
#endif
  only_dirty_rectangles_are_uploaded("offscreen");
#if defined(__SANITIZE_ADDRESS__)
  __lsan_enable();
#endif
}

void full_frame_mode_uploads_everything(void**) {
  std::unique_ptr<Display> d = open_headless("dummy", true);
  const std::vector<uint32_t> first = filled(3), second = filled(4);
  DirtyRects dirty;
  dirty.add_all(W, H);
  d->upload(first.data(), dirty);
  dirty.add(Rect{1, 1, 2, 2});
  d->upload(second.data(), dirty);
  assert_int_equal(dirty.size(), 0);
  assert_true(shown(*d) == second);
  assert_int_equal(d->stats().bytes_uploaded, 2 * uint64_t(W) * H * 4);
}

void rows_upload(void**) {
  std::unique_ptr<Display> d = open_headless("dummy");
  const std::vector<uint32_t> first = filled(5), second = filled(6);
  d->upload_all(first.data());
  d->upload_rows(second.data(), 8, 16);
  d->upload_rows(second.data(), 40, 99);  // clipped to the frame
  const std::vector<uint32_t> now = shown(*d);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x;
      const bool fresh = (y >= 8 && y < 16) || y >= 40;
      assert_true(now[i] == (fresh ? second[i] : first[i]));
    }
  assert_int_equal(d->stats().bytes_uploaded, uint64_t(W) * (H + 8 + 1) * 4);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(dirty_rectangles_dummy),
      cmocka_unit_test(dirty_rectangles_offscreen),
      cmocka_unit_test(full_frame_mode_uploads_everything),
      cmocka_unit_test(rows_upload),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
