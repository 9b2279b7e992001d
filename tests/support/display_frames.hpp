// What the display and kiosk tests show and read back: a headless window, a frame of
// pseudo-random opaque pixels (every pixel differs from its neighbours, so a misplaced row or
// pitch shows), and the window's pixels.
// Include after cmocka.h (fail_msg).
#pragma once

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "host/display/display.hpp"

namespace furrow_test {

// A window of `width` x `height` on SDL's dummy driver (headless), not full screen.
inline std::unique_ptr<furrow::host::Display> open_dummy_window(int width, int height) {
  setenv("SDL_VIDEODRIVER", "dummy", 1);
  furrow::host::DisplayOptions d;
  d.fullscreen = false;
  d.window_width = width;
  d.window_height = height;
  std::string error;
  std::unique_ptr<furrow::host::Display> display = furrow::host::Display::open(d, error);
  if (!display) fail_msg("%s", error.c_str());
  return display;
}

inline std::vector<uint32_t> noise_frame(int width, int height, uint32_t seed) {
  std::vector<uint32_t> f(size_t(width) * size_t(height));
  uint32_t s = seed;
  for (uint32_t& p : f) {
    s = s * 1664525u + 1013904223u;
    p = 0xff000000u | (s >> 8);
  }
  return f;
}

inline std::vector<uint32_t> window_pixels(furrow::host::Display& d) {
  std::vector<uint32_t> out;
  std::string error;
  if (!d.read_back(out, error)) fail_msg("read back: %s", error.c_str());
  return out;
}

}  // namespace furrow_test
