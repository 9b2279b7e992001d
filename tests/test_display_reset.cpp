// The display losing and finding its screen, on the headless drivers: the events SDL sends when
// a GPU resets, when render targets lose their contents and when the pen display's video is
// unplugged and plugged back are pushed into SDL's queue (SDL_PushEvent) and handled by
// poll_events. After each, the renderer (or the window's surface) is usable again, the display
// asks for the whole frame, and the frame uploaded then is what is shown; while the screen is
// gone nothing is uploaded or presented. The whole kiosk loop, given the same events while it
// replays the demo, makes its display again and goes on, and ends showing its canvas exactly.
#include <SDL.h>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "hal/replay/replay.hpp"
#include "host/display/display.hpp"
#include "host/kiosk/kiosk_loop.hpp"
#include "host/kiosk/pen_connection.hpp"
#include "host/model.hpp"
#include "host/recordings.hpp"
#include "host/session.hpp"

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

constexpr int W = 53, H = 37;

std::unique_ptr<Display> open_presenting(const char* driver, PresentPath path) {
  setenv("SDL_VIDEODRIVER", driver, 1);
  DisplayOptions o;
  o.window_width = W;
  o.window_height = H;
  o.present = path;
  o.present_headless = true;  // presents go, as on a screen
  std::string error;
  std::unique_ptr<Display> d = Display::open(o, error);
  if (!d) fail_msg("open on %s: %s", driver, error.c_str());
  if (!d->create_frame(W, H, error)) fail_msg("frame: %s", error.c_str());
  assert_true(d->path() == path);
  assert_true(d->presenting());
  return d;
}

std::vector<uint32_t> filled(uint32_t seed) { return furrow_test::noise_frame(W, H, seed); }

std::vector<uint32_t> shown(Display& d) { return furrow_test::window_pixels(d); }

void push(uint32_t type) {
  SDL_Event ev{};
  ev.type = type;
  assert_int_equal(SDL_PushEvent(&ev), 1);
}

void push_display(uint8_t event, uint32_t display) {
  SDL_Event ev{};
  ev.type = SDL_DISPLAYEVENT;
  ev.display.event = event;
  ev.display.display = display;
  assert_int_equal(SDL_PushEvent(&ev), 1);
}

// The whole frame goes up after the display asked for it, and is what is shown and presented.
void upload_after_reset(Display& d, const std::vector<uint32_t>& frame) {
  assert_true(d.take_reset());
  assert_false(d.take_reset());  // asked once
  assert_true(d.needs_present());
  d.upload_all(frame.data());
  assert_true(shown(d) == frame);
  const uint64_t presents = d.stats().frames_presented;
  d.present();
  assert_int_equal(d.stats().frames_presented, presents + 1);
}

void device_reset(const char* driver, PresentPath path) {
  std::unique_ptr<Display> d = open_presenting(driver, path);
  d->upload_all(filled(1).data());
  d->present();
  push(SDL_RENDER_DEVICE_RESET);
  d->poll_events(false);
  assert_int_equal(d->stats().rebuilds, 1);
  assert_true(d->path() == path);
  upload_after_reset(*d, filled(2));
  // And again: nothing was left half made the first time.
  push(SDL_RENDER_DEVICE_RESET);
  d->poll_events(false);
  assert_int_equal(d->stats().rebuilds, 2);
  upload_after_reset(*d, filled(3));
  // Dirty rectangles work as before on what was made again.
  const std::vector<uint32_t> next = filled(4);
  DirtyRects dirty;
  dirty.add(Rect{2, 3, 9, 8});
  d->upload(next.data(), dirty);
  const std::vector<uint32_t> now = shown(*d), before = filled(3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x;
      const bool in = x >= 2 && x < 9 && y >= 3 && y < 8;
      assert_true(now[i] == (in ? next[i] : before[i]));
    }
}

void device_reset_texture_offscreen(void**) { device_reset("offscreen", PresentPath::texture); }
void device_reset_surface_offscreen(void**) { device_reset("offscreen", PresentPath::surface); }
void device_reset_texture_dummy(void**) { device_reset("dummy", PresentPath::texture); }
void device_reset_surface_dummy(void**) { device_reset("dummy", PresentPath::surface); }

void targets_reset_reuploads(void**) {
  std::unique_ptr<Display> d = open_presenting("offscreen", PresentPath::texture);
  d->upload_all(filled(5).data());
  push(SDL_RENDER_TARGETS_RESET);
  d->poll_events(false);
  assert_int_equal(d->stats().rebuilds, 0);  // the textures survive: only their contents go up again
  upload_after_reset(*d, filled(6));
}

void screen_unplugged_and_back(PresentPath path) {
  std::unique_ptr<Display> d = open_presenting("offscreen", path);
  const std::vector<uint32_t> first = filled(7), meanwhile = filled(8), back = filled(9);
  d->upload_all(first.data());
  d->present();
  // Another display going away changes nothing.
  push_display(SDL_DISPLAYEVENT_DISCONNECTED, 5);
  d->poll_events(false);
  assert_false(d->screen_lost());
  assert_true(d->presenting());

  push_display(SDL_DISPLAYEVENT_DISCONNECTED, 0);
  d->poll_events(false);
  assert_true(d->screen_lost());
  assert_false(d->presenting());
  assert_int_equal(d->stats().screen_losses, 1);
  // While it is gone the loop goes on drawing: uploads are dropped, the dirty list still clears.
  const uint64_t bytes = d->stats().bytes_uploaded;
  DirtyRects dirty;
  dirty.add_all(W, H);
  d->upload(meanwhile.data(), dirty);
  d->upload_rows(meanwhile.data(), 0, H);
  assert_int_equal(dirty.size(), 0);
  assert_int_equal(d->stats().bytes_uploaded, bytes);
  assert_int_equal(d->until_present_us(0), 0);  // nothing to wait for
  d->wait(1000);                                  // returns at once: the loop does not block on a lost screen

  push_display(SDL_DISPLAYEVENT_CONNECTED, 0);
  d->poll_events(false);
  assert_false(d->screen_lost());
  assert_true(d->presenting());
  assert_int_equal(d->stats().rebuilds, 1);
  upload_after_reset(*d, back);
}

void unplugged_texture(void**) { screen_unplugged_and_back(PresentPath::texture); }
void unplugged_surface(void**) { screen_unplugged_and_back(PresentPath::surface); }

// While the loop replays the demo: a device reset at the 10th present, the screen unplugged at
// the 20th, back 150 turns later; the loop ends after 600 turns.
class Unplugger final : public LoopObserver {
 public:
  void presented(int64_t, int64_t) override {
    ++presents;
    if (presents == 10) push(SDL_RENDER_DEVICE_RESET);
    if (presents == 20) push_display(SDL_DISPLAYEVENT_DISCONNECTED, 0);
  }
  bool enough() const override {
    ++turns;
    if (presents >= 20 && !replugged && ++turns_unplugged == 150) {
      push_display(SDL_DISPLAYEVENT_CONNECTED, 0);
      replugged = true;
      presents_at_replug = presents;
    }
    return turns >= 600;
  }
  int presents = 0;
  mutable int turns = 0, turns_unplugged = 0, presents_at_replug = 0;
  mutable bool replugged = false;
};

void the_kiosk_loop_goes_on(void**) {
  setenv("SDL_VIDEODRIVER", "offscreen", 1);
  const Size size{192, 120};
  DisplayOptions o;
  o.window_width = size.width;
  o.window_height = size.height;
  o.present = PresentPath::surface;
  o.present_headless = true;
  std::string error;
  std::unique_ptr<Display> d = Display::open(o, error);
  assert_non_null(d.get());
  assert_true(d->create_frame(size.width, size.height, error));
  Session session(Model::load("builtin:seashell"), size, default_view);
  hal::ReplayOptions ro;
  ro.pace = hal::ReplayPace::realtime;
  ro.max_pause_us = 0;
  PenConnection pen(open_embedded_demo(ro), size);
  Unplugger watch;
  KioskLoopOptions lo;
  lo.threads = 2;
  lo.observer = &watch;
  KioskLoop loop(*d, session, pen, lo);
  assert_true(loop.show_background());
  loop.run();
  loop.finish();
  assert_int_equal(d->stats().rebuilds, 2);  // the device reset, and the screen coming back
  assert_int_equal(d->stats().screen_losses, 1);
  assert_false(d->screen_lost());
  assert_true(watch.replugged);
  assert_true(watch.presents > watch.presents_at_replug);  // presents went on once it was back
  assert_true(pen.feeder()->strokes() > 0);
  // What is shown is the canvas, strokes drawn while the screen was gone included.
  assert_true(shown(*d) == std::vector<uint32_t>(session.canvas().framebuffer(),
                                                 session.canvas().framebuffer() + size_t(size.width) * size.height));
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(device_reset_texture_offscreen),
      cmocka_unit_test(device_reset_surface_offscreen),
      cmocka_unit_test(device_reset_texture_dummy),
      cmocka_unit_test(device_reset_surface_dummy),
      cmocka_unit_test(targets_reset_reuploads),
      cmocka_unit_test(unplugged_texture),
      cmocka_unit_test(unplugged_surface),
      cmocka_unit_test(the_kiosk_loop_goes_on),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
