// Integer fit of the tablet area to the screen. Built without floating-point registers.
#include "calib/calib.hpp"

namespace furrow::calib {
namespace {


constexpr int max_screen_side = 32767;

int clamp_side(int v) { return v < 1 ? 1 : (v > max_screen_side ? max_screen_side : v); }

// round(q * 2^16 / den), half away from zero, for den > 0. |q| stays below 2^49 (a doubled
// int32 offset times a screen side), so the product is formed in two parts: the integer part
// times 2^16 cannot overflow once it is bounded, and the remainder times 2^17 stays below 2^51.
int64_t scale_to_raw(int64_t q, int64_t den) {
  const bool negative = q < 0;
  const int64_t mag = negative ? -q : q;
  const int64_t whole = mag / den;
  const int64_t rem = mag % den;
  // Anything past 2^17 pixels saturates later anyway.
  const int64_t raw = whole > (int64_t(1) << 17) ? (int64_t(1) << 40)
                                                  : whole * fx::one_raw + (rem * 2 * fx::one_raw + den) / (2 * den);
  return negative ? -raw : raw;
}

// round(num / den), half away from zero, for den > 0.
int64_t round_div(int64_t num, int64_t den) { return num >= 0 ? (num + den / 2) / den : -((-num + den / 2) / den); }

// A position along the area in units of 2^-24 of its span (Matrix's), kept within 64 spans of
// it so the products below stay in 64 bits on every CPU (no 128-bit integers on 32-bit ones).
int64_t normalised(int64_t d, int64_t span) {
  const int64_t limit = int64_t(64) << Matrix::frac_bits;
  const int64_t n = round_div(d * Matrix::one, span);  // |d| < 2^33, so below 2^57
  return n > limit ? limit : (n < -limit ? -limit : n);
}

// (a*u + b*v + c) * side in fx raw, u and v normalised: coefficients below 2^31 times positions
// within 2^30 stay below 2^62; the sum, within 2^39 units of 2^-24, times a side below 2^15 too.
int64_t matrix_row_raw(const int32_t* row, int64_t u, int64_t v, int side) {
  const int64_t s = round_div(int64_t(row[0]) * u + int64_t(row[1]) * v, Matrix::one) + row[2];
  return round_div(s * side, Matrix::one / fx::one_raw);
}

}  // namespace

PenToScreen::PenToScreen(const Area& tablet, int screen_width, int screen_height, Rotation rotation)
    : area_(tablet), rotation_(rotation) {
  if (area_.x_min > area_.x_max) {
    const int32_t t = area_.x_min;
    area_.x_min = area_.x_max;
    area_.x_max = t;
  }
  if (area_.y_min > area_.y_max) {
    const int32_t t = area_.y_min;
    area_.y_min = area_.y_max;
    area_.y_max = t;
  }
  screen_w_ = clamp_side(screen_width);
  screen_h_ = clamp_side(screen_height);

  const int64_t span_x = int64_t(area_.x_max) - area_.x_min;
  const int64_t span_y = int64_t(area_.y_max) - area_.y_min;
  const bool quarter = rotation == Rotation::cw90 || rotation == Rotation::ccw90;
  // The area's extent along the screen's x (u) and y (v) once rotated.
  const int64_t u = quarter ? span_y : span_x;
  const int64_t v = quarter ? span_x : span_y;
  const int64_t w1 = screen_w_ - 1, h1 = screen_h_ - 1;  // first to last pixel centre

  if (u == 0 && v == 0) {
    num_ = 0;
    den_ = 1;
  } else if (u > 0 && (v == 0 || w1 * v <= h1 * u)) {
    num_ = w1;  // the width limits the fit: bars above and below
    den_ = 2 * u;
  } else {
    num_ = h1;  // the height limits the fit: bars left and right
    den_ = 2 * v;
  }
  sum_x_ = int64_t(area_.x_min) + area_.x_max;
  sum_y_ = int64_t(area_.y_min) + area_.y_max;
  off_x_ = int64_t(screen_w_) * (fx::one_raw / 2);
  off_y_ = int64_t(screen_h_) * (fx::one_raw / 2);
}

void PenToScreen::calibrate(const Matrix& m) {
  matrix_ = m;
  calibrated_ = true;
}

void PenToScreen::map_calibrated(int32_t x, int32_t y, fx& px, fx& py) const {
  const int64_t sx = int64_t(area_.x_max) - area_.x_min, sy = int64_t(area_.y_max) - area_.y_min;
  if (sx == 0 || sy == 0) {
    px = fx::saturate(off_x_);
    py = fx::saturate(off_y_);
    return;
  }
  const int64_t u = normalised(int64_t(x) - area_.x_min, sx), v = normalised(int64_t(y) - area_.y_min, sy);
  px = fx::saturate(matrix_row_raw(matrix_.raw, u, v, screen_w_));
  py = fx::saturate(matrix_row_raw(matrix_.raw + 3, u, v, screen_h_));
}

void PenToScreen::map(int32_t x, int32_t y, fx& px, fx& py) const {
  if (calibrated_) return map_calibrated(x, y, px, py);
  const int64_t a = 2 * int64_t(x) - sum_x_;  // doubled offsets from the area's centre
  const int64_t b = 2 * int64_t(y) - sum_y_;
  int64_t u = a, v = b;
  switch (rotation_) {
    case Rotation::none: break;
    case Rotation::cw90: u = -b; v = a; break;
    case Rotation::half: u = -a; v = -b; break;
    case Rotation::ccw90: u = b; v = -a; break;
  }
  px = fx::saturate(off_x_ + scale_to_raw(u * num_, den_));
  py = fx::saturate(off_y_ + scale_to_raw(v * num_, den_));
}

}  // namespace furrow::calib
