// Pen-to-screen mapping: which part of the tablet covers which part of the screen.
//
// The tablet's active area is fitted to the screen with its aspect ratio kept (the unused
// margin of the tablet maps off-screen), optionally rotated by a multiple of 90 degrees.
// Integer arithmetic only, so the same recording lands on the same pixels everywhere.
#pragma once

#include <cstdint>

#include "device/fixed/fixed.hpp"

namespace furrow::calib {

enum class Rotation : uint8_t { none, cw90, half, ccw90 };

struct Area {
  int32_t x_min = 0, y_min = 0, x_max = 0, y_max = 0;  // inclusive device units
};

class PenToScreen {
 public:
  PenToScreen() = default;
  PenToScreen(const Area& tablet, int screen_width, int screen_height, Rotation rotation = Rotation::none);
  // Device units to pixels (fx). Points outside the mapped area may land off-screen.
  void map(int32_t x, int32_t y, furrow::fx& px, furrow::fx& py) const;
 private:
  Area area_{};
  Rotation rotation_ = Rotation::none;
  int64_t num_ = 1, den_ = 1;  // pixels per device unit = num / den
  int64_t off_x_ = 0, off_y_ = 0;  // fx raw offsets that centre the area
  int screen_w_ = 0, screen_h_ = 0;
};

}  // namespace furrow::calib
