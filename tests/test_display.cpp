// The SDL display on the headless drivers (dummy and offscreen; no screen needed), on both ways
// to the screen (the streaming texture and the window's surface): only the dirty rectangles go
// up, from the right place in the frame, the dirty list is cleared, and the counters add up;
// the pen cursor is an overlay that never touches the frame; presents keep to the refresh.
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

#include "tests/support/display_frames.hpp"

using namespace furrow;
using namespace furrow::host;

namespace {

constexpr int W = 67, H = 41;  // odd sizes catch pitch mistakes

std::unique_ptr<Display> open_headless(const char* driver, bool full_frame = false, PresentPath path = PresentPath::automatic) {
  setenv("SDL_VIDEODRIVER", driver, 1);
  DisplayOptions o;
  o.fullscreen = true;  // ignored headless
  o.window_width = W;
  o.window_height = H;
  o.full_frame_upload = full_frame;
  o.present = path;
  std::string error;
  std::unique_ptr<Display> d = Display::open(o, error);
  if (!d) fail_msg("open on %s: %s", driver, error.c_str());
  assert_true(d->headless());
  assert_string_equal(d->driver().c_str(), driver);
  if (!d->create_frame(W, H, error)) fail_msg("frame: %s", error.c_str());
  // Headless the renderer is SDL's software one: the frame goes to the window's surface.
  assert_true(d->path() == (path == PresentPath::automatic ? PresentPath::surface : path));
  return d;
}

std::vector<uint32_t> filled(uint32_t seed) { return furrow_test::noise_frame(W, H, seed); }

std::vector<uint32_t> shown(Display& d) { return furrow_test::window_pixels(d); }

bool inside(const Rect& r, int x, int y) { return x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1; }

void only_dirty_rectangles_are_uploaded(const char* driver, PresentPath path) {
  std::unique_ptr<Display> d = open_headless(driver, false, path);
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

void dirty_rectangles_dummy(void**) {
  only_dirty_rectangles_are_uploaded("dummy", PresentPath::surface);
  only_dirty_rectangles_are_uploaded("dummy", PresentPath::texture);
}
// SDL's offscreen driver loads Mesa for EGL, and Mesa leaks at exit: under the leak checker,
// allocations made while this test runs are not counted.
void dirty_rectangles_offscreen(void**) {
#if defined(__SANITIZE_ADDRESS__)
  __lsan_disable();
#endif
  only_dirty_rectangles_are_uploaded("offscreen", PresentPath::surface);
  only_dirty_rectangles_are_uploaded("offscreen", PresentPath::texture);
#if defined(__SANITIZE_ADDRESS__)
  __lsan_enable();
#endif
}

// The pen cursor is drawn over the frame on its way to the window and never into the frame;
// where it was, the frame's pixels come back; a present that only moves it sends only the two
// cursor rectangles.
void the_cursor_is_an_overlay(void**) {
  std::unique_ptr<Display> d = open_headless("dummy", false, PresentPath::surface);
  const std::vector<uint32_t> frame = filled(7), kept = frame;
  DirtyRects dirty;
  dirty.add_all(W, H);
  d->upload(frame.data(), dirty);
  d->present();
  const uint64_t sent_before = d->stats().pixels_sent;
  PenCursor c;
  c.visible = true;
  c.x = fx::from_int(20);
  c.y = fx::from_int(15);
  d->set_cursor(c);
  assert_true(d->needs_present());
  d->present();
  const std::vector<uint32_t> first = shown(*d);
  const Rect at_first{20 - 11, 15 - 11, 20 + 12, 15 + 12};
  int covered = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x;
      if (!inside(at_first, x, y) && first[i] != frame[i]) fail_msg("pixel %d,%d changed outside the cursor", x, y);
      covered += first[i] != frame[i];
    }
  assert_true(covered > 40);
  assert_true(frame == kept);
  assert_true(d->stats().pixels_sent - sent_before == uint64_t(at_first.area()));
  // Moved: the old place shows the frame again.
  c.x = fx::from_int(45);
  c.y = fx::from_int(25);
  d->set_cursor(c);
  d->present();
  const std::vector<uint32_t> second = shown(*d);
  const Rect at_second{45 - 11, 25 - 11, 45 + 12, 25 + 12};
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x;
      if (!inside(at_second, x, y) && second[i] != frame[i]) fail_msg("pixel %d,%d not repaired", x, y);
    }
  // Ink arriving under the cursor is drawn under it, the cursor stays on top.
  std::vector<uint32_t> inked = frame;
  for (int y = 20; y < 30; ++y)
    for (int x = 40; x < 50; ++x) inked[size_t(y) * W + x] = 0xff101010u;
  dirty.add(Rect{40, 20, 50, 30});
  d->upload(inked.data(), dirty);
  d->present();
  const std::vector<uint32_t> third = shown(*d);
  int ink_shows = 0, ring_shows = 0;
  for (int y = 20; y < 30; ++y)
    for (int x = 40; x < 50; ++x) {
      const size_t i = size_t(y) * W + x;
      (third[i] == inked[i] ? ink_shows : ring_shows) += 1;
    }
  assert_true(ink_shows > 20 && ring_shows > 4);
  // Hidden: the window shows the frame, all of it.
  c.visible = false;
  d->set_cursor(c);
  d->present();
  assert_true(shown(*d) == inked);
  // Nothing changed: nothing to present.
  d->set_cursor(c);
  assert_false(d->needs_present());
}

// Presents keep to the refresh rate, and the display says when the next may go.
void presents_keep_to_the_refresh(void**) {
  setenv("SDL_VIDEODRIVER", "dummy", 1);
  DisplayOptions o;
  o.window_width = W;
  o.window_height = H;
  o.present_headless = true;
  std::string error;
  std::unique_ptr<Display> d = Display::open(o, error);
  assert_non_null(d.get());
  assert_true(d->create_frame(W, H, error));
  assert_true(d->presenting());
  const std::vector<uint32_t> frame = filled(9);
  d->upload_all(frame.data());
  d->present();
  const int64_t after = d->slot_us() - 1000000 / d->refresh_hz();
  d->upload_all(frame.data());
  assert_false(d->present_due(after));
  assert_int_equal(d->until_present_us(after), 1000000 / d->refresh_hz());
  assert_true(d->present_due(d->slot_us()));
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
      cmocka_unit_test(the_cursor_is_an_overlay),
      cmocka_unit_test(presents_keep_to_the_refresh),
      cmocka_unit_test(full_frame_mode_uploads_everything),
      cmocka_unit_test(rows_upload),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
