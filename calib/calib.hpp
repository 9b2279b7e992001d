// Pen-to-screen mapping: which part of the tablet covers which part of the screen.
//
// The tablet's active area is fitted to the screen with its aspect ratio kept (the unused
// margin of the tablet maps off-screen), optionally rotated by a multiple of 90 degrees.
// Integer arithmetic only, so the same recording lands on the same pixels everywhere.
//
// The area's edges land on the centres of the outermost pixels (x + 1/2 in the renderer's
// convention): along the axis that limits the fit, area min maps to 0.5 and area max to
// size - 0.5; along the other axis the area is centred (letterbox or pillarbox bars). The
// centre of the area always maps to the centre of the screen, and rounding is symmetric about
// it, so a half turn is an exact mirror of the unrotated mapping.
#pragma once

#include <cstdint>

#include "device/fixed/fixed.hpp"

namespace furrow::calib {

// How the tablet lies relative to the screen. cw90: the tablet is turned a quarter turn
// clockwise, so its top edge (y_min) faces the screen's right edge and its left edge (x_min)
// faces the top. half: upside down (its top edge at the bottom). ccw90: a quarter turn
// counter-clockwise (its top edge faces the screen's left).
enum class Rotation : uint8_t { none, cw90, half, ccw90 };

struct Area {
  int32_t x_min = 0, y_min = 0, x_max = 0, y_max = 0;  // inclusive device units
};

// A pen display's calibration in libinput's LIBINPUT_CALIBRATION_MATRIX convention: the first
// two rows [a b c; d e f] of a matrix taking the device position, normalised to 0..1 over the
// tablet's area, to the screen position normalised to 0..1 over its width and height (screen
// edges, not pixel centres). The identity is 1 0 0 0 1 0. Coefficients in units of 2^-24, so
// the same numbers map the same pen to the same pixels everywhere.
struct Matrix {
  static constexpr int frac_bits = 24;
  static constexpr int64_t one = int64_t(1) << frac_bits;
  int32_t raw[6] = {int32_t(one), 0, 0, 0, int32_t(one), 0};
  bool identity() const { return *this == Matrix{}; }
  friend bool operator==(const Matrix&, const Matrix&) = default;
};

class PenToScreen {
 public:
  // The identity: one pixel per device unit, no offset.
  PenToScreen() = default;
  // An area with min > max on an axis is taken with the two swapped. Screen sides are clamped
  // to 1..32767 (the pixel range of fx). An area of zero width and height maps everything to
  // the screen's centre.
  PenToScreen(const Area& tablet, int screen_width, int screen_height, Rotation rotation = Rotation::none);
  // A pen display: the whole area onto the whole screen through `m` (the aspect fit and the
  // rotation give way to the matrix, which holds both).
  void calibrate(const Matrix& m);
  // Device units to pixels (fx). Points outside the mapped area may land off-screen; results
  // beyond the fx range saturate. Any int32 input is safe.
  void map(int32_t x, int32_t y, furrow::fx& px, furrow::fx& py) const;

  const Area& area() const { return area_; }
  const Matrix& matrix() const { return matrix_; }
  bool calibrated() const { return calibrated_; }
  Rotation rotation() const { return rotation_; }
  int screen_width() const { return screen_w_; }
  int screen_height() const { return screen_h_; }

 private:
  Area area_{};
  Rotation rotation_ = Rotation::none;
  // Pixels per device unit = num / den. Offsets from the area's centre are taken doubled
  // (2x - x_min - x_max) so the centre is exact, which puts a factor 2 into den.
  int64_t num_ = 1, den_ = 2;
  int64_t sum_x_ = 0, sum_y_ = 0;  // x_min + x_max, y_min + y_max
  int64_t off_x_ = 0, off_y_ = 0;  // fx raw position of the area's centre on screen
  int screen_w_ = 0, screen_h_ = 0;
  Matrix matrix_{};
  bool calibrated_ = false;
  void map_calibrated(int32_t x, int32_t y, furrow::fx& px, furrow::fx& py) const;
};

}  // namespace furrow::calib
