#include "device/ink/ink.hpp"

#include <cstring>

namespace furrow {

Rect rect_union(const Rect& a, const Rect& b) {
  if (a.empty()) return b.empty() ? Rect{} : b;
  if (b.empty()) return a;
  return {imin(a.x0, b.x0), imin(a.y0, b.y0), imax(a.x1, b.x1), imax(a.y1, b.y1)};
}

Rect rect_intersection(const Rect& a, const Rect& b) {
  const Rect r{imax(a.x0, b.x0), imax(a.y0, b.y0), imin(a.x1, b.x1), imin(a.y1, b.y1)};
  return r.empty() ? Rect{} : r;
}

namespace {

// Overlapping, or sharing a piece of border; a shared corner alone does not count.
bool overlaps_or_touches(const Rect& a, const Rect& b) {
  if (a.x0 > b.x1 || b.x0 > a.x1 || a.y0 > b.y1 || b.y0 > a.y1) return false;
  const bool x_meet_only = a.x0 == b.x1 || b.x0 == a.x1;
  const bool y_meet_only = a.y0 == b.y1 || b.y0 == a.y1;
  return !(x_meet_only && y_meet_only);
}

}  // namespace

void DirtyRects::remove(int index) {
  rects_[index] = rects_[count_ - 1];
  --count_;
}

void DirtyRects::merge_cascade(int index) {
  bool merged = true;
  while (merged) {
    merged = false;
    for (int j = 0; j < count_; ++j) {
      if (j == index || !overlaps_or_touches(rects_[index], rects_[j])) continue;
      rects_[index] = rect_union(rects_[index], rects_[j]);
      if (index == count_ - 1) index = j;  // remove() moves the last rectangle into slot j
      remove(j);
      merged = true;
      break;
    }
  }
}

void DirtyRects::add(const Rect& r) {
  if (r.empty()) return;
  rects_[count_++] = r;
  merge_cascade(count_ - 1);
  while (count_ > capacity) {
    int best_i = 0, best_j = 1;
    int64_t best_waste = INT64_MAX;
    for (int i = 0; i < count_; ++i) {
      for (int j = i + 1; j < count_; ++j) {
        const int64_t waste = rect_union(rects_[i], rects_[j]).area() - rects_[i].area() - rects_[j].area();
        if (waste < best_waste) {
          best_waste = waste;
          best_i = i;
          best_j = j;
        }
      }
    }
    rects_[best_i] = rect_union(rects_[best_i], rects_[best_j]);
    remove(best_j);  // best_j > best_i, so best_i keeps its slot
    merge_cascade(best_i);
  }
}

int64_t DirtyRects::area() const {
  int64_t sum = 0;
  for (int i = 0; i < count_; ++i) sum += rects_[i].area();
  return sum;
}

namespace {

// Geometry is done in Q8 pixels (1/256 px) in 64-bit integers: after clipping every product
// stays below 2^58, and 1/256 px is the resolution the 8-bit coverage can show anyway.
constexpr int64_t sub = 256;
constexpr int64_t half_sub = 128;
constexpr int64_t t_one = int64_t(1) << 24;  // clip parameters in Q24
constexpr int max_layer_side = 16384;

constexpr int64_t floor_div(int64_t n, int64_t d) { return n >= 0 ? n / d : -((-n + d - 1) / d); }
constexpr int64_t ceil_div(int64_t n, int64_t d) { return -floor_div(-n, d); }
constexpr int64_t shift_round(int64_t v, int s) { return (v + (int64_t(1) << (s - 1))) >> s; }
constexpr int64_t clamp64(int64_t v, int64_t lo, int64_t hi) { return v < lo ? lo : (v > hi ? hi : v); }

// round(2^24 / d) for d in 1..255.
struct Reciprocals {
  uint32_t v[256];
  constexpr Reciprocals() : v{} {
    for (uint32_t d = 1; d < 256; ++d) v[d] = ((uint32_t(1) << 24) + d / 2) / d;
  }
};
constexpr Reciprocals reciprocals{};

// round(num * 255 / den) for 0 <= num <= den <= 255, den > 0: the step that takes a pixel from
// one coverage of a stroke to a larger one.
inline uint32_t scaled_ratio(uint32_t num, uint32_t den) {
  const uint32_t r = uint32_t((uint64_t(num) * 255 * reciprocals.v[den] + (uint64_t(1) << 23)) >> 24);
  return r > 255 ? 255 : r;
}

// Every channel of p times k / 255, rounded, two channels per multiply.
inline uint32_t scale255(uint32_t p, uint32_t k) {
  uint32_t rb = (p & 0x00ff00ffu) * k + 0x00800080u;
  rb = ((rb + ((rb >> 8) & 0x00ff00ffu)) >> 8) & 0x00ff00ffu;
  uint32_t ag = ((p >> 8) & 0x00ff00ffu) * k + 0x00800080u;
  ag = (ag + ((ag >> 8) & 0x00ff00ffu)) & 0xff00ff00u;
  return rb | ag;
}

// Every channel of p times k / 65536 (k <= 65536), rounded.
inline uint32_t scale_q16(uint32_t p, uint32_t k) {
  uint32_t out = 0;
  for (int shift = 0; shift < 32; shift += 8) out |= ((((p >> shift) & 0xffu) * k + 32768u) >> 16) << shift;
  return out;
}

struct Channels {
  int64_t a, r, g, b;
};
constexpr Channels unpack(Rgba c) { return {int64_t(c >> 24), int64_t((c >> 16) & 0xff), int64_t((c >> 8) & 0xff), int64_t(c & 0xff)}; }
constexpr int64_t lerp_q(int64_t v0, int64_t v1, int64_t t, int bits) { return v0 + shift_round((v1 - v0) * t, bits); }
Channels lerp_channels(const Channels& c0, const Channels& c1, int64_t t, int bits) {
  return {lerp_q(c0.a, c1.a, t, bits), lerp_q(c0.r, c1.r, t, bits), lerp_q(c0.g, c1.g, t, bits), lerp_q(c0.b, c1.b, t, bits)};
}

// Liang-Barsky for one edge (inside where p * t <= q), parameters in Q24 rounded outward so the
// clipped segment never gets shorter than the exact one.
bool clip_edge(int64_t p, int64_t q, int64_t& t0, int64_t& t1) {
  if (p == 0) return q >= 0;
  if (p < 0) {
    t0 = imax(t0, floor_div(-q * t_one, -p));
  } else {
    t1 = imin(t1, ceil_div(q * t_one, p));
  }
  return t0 <= t1;
}

constexpr uint64_t sqrt_exact(uint64_t v) {
  uint64_t r = 0, bit = uint64_t(1) << 62;
  while (bit > v) bit >>= 2;
  for (; bit != 0; bit >>= 2) {
    if (v >= r + bit) {
      v -= r + bit;
      r = (r >> 1) + bit;
    } else {
      r >>= 1;
    }
  }
  return r;
}

// floor(sqrt((64 + i) * 2^56)), i = 0..192: sqrt over [2^62, 2^64] in 192 even steps.
struct SqrtTable {
  uint64_t v[193];
  constexpr SqrtTable() : v{} {
    for (int i = 0; i < 192; ++i) v[i] = sqrt_exact(uint64_t(64 + i) << 56);
    v[192] = uint64_t(1) << 32;
  }
};
constexpr SqrtTable sqrt_table{};

// sqrt(v) without a division, never above the exact root and below it by at most
// 2^-17 * sqrt(v) + 1: normalise by an even shift and interpolate the table. The antialiased
// rim of every cap needs one per pixel, and there the two divisions of an exact root were a
// fifth of the whole raster time.
inline uint64_t sqrt_approx(uint64_t v) {
  if (v == 0) return 0;
  const int shift = __builtin_clzll(v) & ~1;
  const uint64_t n = v << shift;
  const uint64_t i = (n >> 56) - 64;
  const uint64_t frac = (n >> 40) & 0xffff;
  const uint64_t r = sqrt_table.v[i] + (((sqrt_table.v[i + 1] - sqrt_table.v[i]) * frac) >> 16);
  return r >> (shift / 2);
}

// Radii up to this (Q8, 256 px) take the approximate root: its error stays below 1.5/256 px.
constexpr int64_t approx_root_radius = int64_t(256) * sub;

// Coverage (0..256) of a pixel centre at squared distance d2 (Q16) from a disc of radius r (Q8).
inline int64_t disc_coverage(int64_t d2, int64_t r, int64_t inner2, int64_t outer2) {
  if (d2 >= outer2) return 0;
  if (d2 <= inner2) return sub;
  const int64_t d = r <= approx_root_radius ? int64_t(sqrt_approx(uint64_t(d2))) : int64_t(isqrt64(uint64_t(d2)));
  return clamp64(half_sub - (d - r), 0, sub);
}

// One segment after clipping, in Q8 pixels.
struct Piece {
  int64_t ax, ay, bx, by;
  int64_t ra, rb;  // radii of the shape, at least half a pixel
  int64_t wa, wb;  // widths as given (for the fading of sub-pixel lines)
  int64_t da, db;  // depth, fx raw
  Channels ca, cb;
};

int64_t width_q8(fx w) { return int64_t(clamp(w, fx{}, InkLayer::max_width).raw) >> 8; }

void set_radii(Piece& p) {
  p.ra = imax(p.wa, sub) / 2;
  p.rb = imax(p.wb, sub) / 2;
}

// The part [t0, t1] (Q24) of a piece, every attribute interpolated.
Piece sub_piece(const Piece& o, int64_t t0, int64_t t1) {
  auto at = [](int64_t v0, int64_t v1, int64_t t) { return lerp_q(v0, v1, t, 24); };
  Piece p;
  p.ax = at(o.ax, o.bx, t0), p.bx = at(o.ax, o.bx, t1);
  p.ay = at(o.ay, o.by, t0), p.by = at(o.ay, o.by, t1);
  p.wa = at(o.wa, o.wb, t0), p.wb = at(o.wa, o.wb, t1);
  p.da = at(o.da, o.db, t0), p.db = at(o.da, o.db, t1);
  p.ca = lerp_channels(o.ca, o.cb, t0, 24), p.cb = lerp_channels(o.ca, o.cb, t1, 24);
  set_radii(p);
  return p;
}

// Where and how a piece is drawn: a width x height layer of which rows [row0, row0 + rows) are
// held in `pixels`, `cover` and `depth`.
struct Target {
  Rgba* pixels;
  uint8_t* cover;
  int width, height;
  int row0, rows;
  Rect clip;  // pixels outside are left as they are
  const int32_t* depth;  // nullptr: no depth test
  int64_t tolerance;
};

// Rasterises one clipped piece; returns the rectangle of changed pixels.
template <bool Erase>
Rect raster_piece(const Target& out, const Piece& s) {
  const int64_t dx = s.bx - s.ax, dy = s.by - s.ay;
  // The length to 8 + extra bits: a short piece's unit vector would otherwise be off by up to
  // 1/len and misplace its edges by a visible fraction of a level.
  const uint64_t len2 = uint64_t(dx * dx + dy * dy);  // Q16
  int extra = 0;
  while (extra < 8 && len2 < (uint64_t(1) << (60 - 2 * extra))) ++extra;
  const int64_t len_fine = int64_t(isqrt64(len2 << (2 * extra)));  // Q(8 + extra)
  const int64_t len = (len_fine + (int64_t(1) << extra >> 1)) >> extra;  // Q8
  const int64_t r_max = imax(s.ra, s.rb);
  // The hull of the two end discs is one disc when one contains the other (or a == b).
  const bool one_disc = len == 0 || (s.ra > s.rb ? s.ra - s.rb : s.rb - s.ra) >= len;
  const int64_t disc_x = s.ra >= s.rb ? s.ax : s.bx, disc_y = s.ra >= s.rb ? s.ay : s.by;

  // Frame along the axis: unit vector (Q16). The hull's straight sides make an angle whose sine
  // is (ra - rb) / len with the axis; the sign of the pixel's offset along the normal of a side
  // tells whether the nearest point of the hull is on cap a, on cap b or on that side, which
  // gives the exact distance (the "uneven capsule" construction).
  int64_t ux = 0, uy = 0, sin_side = 0, cos_side = 65536, k_end = 0, len24 = 0, t_scale = 0;
  if (len > 0) {
    ux = floor_div((dx << extra) * 65536 + len_fine / 2, len_fine);
    uy = floor_div((dy << extra) * 65536 + len_fine / 2, len_fine);
    len24 = len << 16;
    t_scale = (int64_t(1) << 40) / len;  // t (Q16) = u (Q24) * t_scale >> 40, u <= len24
    if (!one_disc) {
      sin_side = floor_div(((s.ra - s.rb) << extra) * 65536 + len_fine / 2, len_fine);
      cos_side = int64_t(isqrt64(uint64_t((int64_t(1) << 32) - sin_side * sin_side)));
      k_end = cos_side * len24;
    }
  }
  const int64_t inner_a = (s.ra - half_sub) * (s.ra - half_sub), outer_a = (s.ra + half_sub) * (s.ra + half_sub);
  const int64_t inner_b = (s.rb - half_sub) * (s.rb - half_sub), outer_b = (s.rb + half_sub) * (s.rb + half_sub);
  const int64_t inner_m = (r_max - half_sub) * (r_max - half_sub), outer_m = (r_max + half_sub) * (r_max + half_sub);

  const bool thin = imin(s.wa, s.wb) < sub;
  const bool one_colour = s.ca.a == s.cb.a && s.ca.r == s.cb.r && s.ca.g == s.cb.g && s.ca.b == s.cb.b;
  const uint32_t colour_a = 0xff000000u | uint32_t(s.ca.r << 16 | s.ca.g << 8 | s.ca.b);

  // Rows whose centres can be within reach of the axis; per row, the columns within reach of
  // the part of the axis inside the row's band (a conservative span, so diagonal strokes do
  // not scan their bounding box).
  const int64_t reach = r_max + half_sub + 4;
  const int64_t row_first =
      imax<int64_t>(imax<int64_t>(out.row0, out.clip.y0), ceil_div(imin(s.ay, s.by) - reach - half_sub, sub));
  const int64_t row_last = imin<int64_t>(imin<int64_t>(out.row0 + out.rows, out.clip.y1) - 1,
                                         floor_div(imax(s.ay, s.by) + reach - half_sub, sub));
  const bool a_is_top = s.ay <= s.by;
  const int64_t top_x = a_is_top ? s.ax : s.bx, top_y = a_is_top ? s.ay : s.by;
  const int64_t bottom_x = a_is_top ? s.bx : s.ax, bottom_y = a_is_top ? s.by : s.ay;

  int32_t changed_x0 = INT32_MAX, changed_x1 = -1, changed_y0 = INT32_MAX, changed_y1 = -1;

  // Rows are a frame width apart, so the hardware never guesses the next one: ask for the
  // lines of every row of a short piece up front so their misses overlap instead of queueing.
  // (Measured: the first touch of the depth buffer was a third of the raster time.)
  if (row_last - row_first < 48) {
    const int64_t x_lo = imax<int64_t>(out.clip.x0, floor_div(imin(s.ax, s.bx) - reach, sub));
    const int64_t x_hi = imin<int64_t>(out.clip.x1 - 1, floor_div(imax(s.ax, s.bx) + reach, sub));
    for (int64_t y = row_first; y <= row_last && x_lo <= x_hi; ++y) {
      const size_t row = size_t(y - out.row0) * size_t(out.width);
      for (int64_t x = x_lo; x <= x_hi + 15; x += 16) {
        const size_t i = row + size_t(imin(x, x_hi));
        __builtin_prefetch(out.pixels + i, 1);
        __builtin_prefetch(out.cover + i, 1);
        if (out.depth != nullptr) __builtin_prefetch(out.depth + i, 0);
      }
    }
  }

  for (int64_t y = row_first; y <= row_last; ++y) {
    const int64_t yc = y * sub + half_sub;
    int64_t span_x0, span_x1;
    if (bottom_y == top_y) {
      span_x0 = imin(top_x, bottom_x);
      span_x1 = imax(top_x, bottom_x);
    } else {
      const int64_t band_lo = imax(yc - reach, top_y), band_hi = imin(yc + reach, bottom_y);
      if (band_lo > band_hi) continue;
      const int64_t run = bottom_x - top_x, rise = bottom_y - top_y;
      const int64_t x_at_lo = top_x + floor_div((band_lo - top_y) * run, rise);
      const int64_t x_at_hi = top_x + floor_div((band_hi - top_y) * run, rise);
      span_x0 = imin(x_at_lo, x_at_hi) - 1;
      span_x1 = imax(x_at_lo, x_at_hi) + 1;
    }
    const int64_t col_first = imax<int64_t>(out.clip.x0, ceil_div(span_x0 - reach - half_sub, sub));
    const int64_t col_last = imin<int64_t>(out.clip.x1 - 1, floor_div(span_x1 + reach - half_sub, sub));
    if (col_first > col_last) continue;

    const int64_t py = yc - s.ay;
    int64_t px = col_first * sub + half_sub - s.ax;
    int64_t u = px * ux + py * uy;        // along the axis, Q24
    int64_t v_signed = py * ux - px * uy;  // across the axis, Q24
    const int64_t du = sub * ux, dv = -sub * uy;
    const size_t row_index = size_t(y - out.row0) * size_t(out.width);
    int32_t row_x0 = INT32_MAX, row_x1 = -1;

    for (int64_t x = col_first; x <= col_last; ++x, px += sub, u += du, v_signed += dv) {
      int64_t cover;
      if (one_disc) {
        const int64_t ex = px + s.ax - disc_x, ey = py + s.ay - disc_y;
        cover = disc_coverage(ex * ex + ey * ey, r_max, inner_m, outer_m);
      } else {
        const int64_t v = v_signed < 0 ? -v_signed : v_signed;
        const int64_t k = cos_side * u - sin_side * v;
        if (k < 0) {
          cover = disc_coverage(px * px + py * py, s.ra, inner_a, outer_a);
        } else if (k > k_end) {
          const int64_t ex = px - dx, ey = py - dy;
          cover = disc_coverage(ex * ex + ey * ey, s.rb, inner_b, outer_b);
        } else {
          const int64_t distance = shift_round(cos_side * v + sin_side * u, 32) - s.ra;
          cover = clamp64(half_sub - distance, 0, sub);
        }
      }
      if (cover == 0) continue;

      const int64_t t = len > 0 ? imin<int64_t>((clamp64(u, 0, len24) * t_scale) >> 40, 65536) : 0;
      const size_t index = row_index + size_t(x);
      if (out.depth != nullptr) {
        const int32_t surface = out.depth[index];
        if (surface == INT32_MAX) continue;
        if (int64_t(surface) < lerp_q(s.da, s.db, t, 16) - out.tolerance) continue;
      }
      int64_t strength = cover << 8;  // Q16
      if (thin) {
        const int64_t w = lerp_q(s.wa, s.wb, t, 16);
        if (w < sub) strength = cover * imax<int64_t>(w, 0);
      }

      const uint32_t before = out.cover[index];
      const Rgba old_pixel = out.pixels[index];
      Rgba new_pixel;
      if constexpr (Erase) {
        const uint32_t erased = uint32_t((255 * strength + 32768) >> 16);
        if (erased <= before) continue;
        out.cover[index] = uint8_t(erased);
        if (old_pixel == 0) continue;
        // What is left is (1 - erased) of the ink under this eraser stroke; (1 - before) of it
        // is left already.
        // In Q16 rather than 8 bits: the rounding of repeated passes at the soft edge would
        // otherwise add up to a visible seam.
        const uint32_t keep = before == 0 ? ((255 - erased) * 65536 + 127) / 255
                                          : ((255 - erased) * reciprocals.v[255 - before] + 128) >> 8;
        new_pixel = scale_q16(old_pixel, keep);
      } else {
        const Channels c = one_colour ? s.ca : lerp_channels(s.ca, s.cb, t, 16);
        const uint32_t alpha = uint32_t((c.a * strength + 32768) >> 16);
        if (alpha <= before) continue;
        out.cover[index] = uint8_t(alpha);
        // Over with the increment that turns "stroke at `before` over the old ink" into
        // "stroke at `alpha` over the old ink".
        const uint32_t step = before == 0 ? alpha : scaled_ratio(alpha - before, 255 - before);
        if (step == 0) continue;
        const uint32_t straight = one_colour ? colour_a : 0xff000000u | uint32_t(c.r << 16 | c.g << 8 | c.b);
        new_pixel = scale255(straight, step) + scale255(old_pixel, 255 - step);
      }
      if (new_pixel == old_pixel) continue;
      out.pixels[index] = new_pixel;
      if (row_x0 == INT32_MAX) row_x0 = int32_t(x);
      row_x1 = int32_t(x);
    }
    if (row_x1 >= 0) {
      changed_x0 = imin(changed_x0, row_x0);
      changed_x1 = imax(changed_x1, row_x1);
      if (changed_y0 == INT32_MAX) changed_y0 = int32_t(y);
      changed_y1 = int32_t(y);
    }
  }
  if (changed_x1 < 0) return {};
  return {changed_x0, changed_y0, changed_x1 + 1, changed_y1 + 1};
}


}  // namespace

void InkLayer::resize_rows(int width, int height, int first, int count) {
  width_ = iclamp(width, 0, max_layer_side);
  height_ = iclamp(height, 0, max_layer_side);
  rows_ = iclamp(count, 0, height_);
  row0_ = iclamp(first, 0, height_ - rows_);
  pixels_.assign(size_t(width_) * size_t(rows_), 0u);
  stroke_cover_.assign(size_t(width_) * size_t(rows_), 0u);
  cover_rect_ = Rect{};
  stroke_open_ = false;
}

void InkLayer::clear() {
  pixels_.assign(pixels_.size(), 0u);
  stroke_cover_.assign(stroke_cover_.size(), 0u);
  cover_rect_ = Rect{};
  stroke_open_ = false;
}

Rect InkLayer::clip_or_all() const {
  const Rect all{0, 0, width_, height_};
  return clipped_ ? rect_intersection(clip_, all) : all;
}

void InkLayer::clip(const Rect& r) {
  clip_ = r;
  clipped_ = true;
}

// The coverage goes with the pixels: a stroke laid here next starts from nothing, as on a layer
// cleared whole.
void InkLayer::clear_rect(const Rect& r) {
  const Rect c = rect_intersection(r, Rect{0, row0_, width_, row0_ + rows_});
  for (int32_t y = c.y0; y < c.y1; ++y) {
    std::memset(pixels_.data() + index(c.x0, y), 0, size_t(c.x1 - c.x0) * sizeof(Rgba));
    std::memset(stroke_cover_.data() + index(c.x0, y), 0, size_t(c.x1 - c.x0));
  }
}

// The coverage the last stroke laid goes: only where it could reach, so a stroke costs its own
// area rather than the layer's.
void InkLayer::forget_stroke_cover() {
  const Rect c = rect_intersection(cover_rect_, Rect{0, row0_, width_, row0_ + rows_});
  for (int32_t y = c.y0; y < c.y1; ++y) std::memset(stroke_cover_.data() + index(c.x0, y), 0, size_t(c.x1 - c.x0));
  cover_rect_ = Rect{};
}

void InkLayer::continue_or_begin_stroke(const InkVertex& a, const InkVertex& b, bool erase) {
  if (!stroke_open_ || erase != stroke_erases_ || a.x != stroke_end_x_ || a.y != stroke_end_y_) {
    forget_stroke_cover();
    stroke_open_ = true;
    stroke_erases_ = erase;
  }
  stroke_end_x_ = b.x;
  stroke_end_y_ = b.y;
}

Rect InkLayer::draw_segment(const InkVertex& a, const InkVertex& b, const int32_t* surface_depth,
                            fx depth_tolerance) {
  return raster<false>(a, b, surface_depth, depth_tolerance);
}

Rect InkLayer::erase_segment(const InkVertex& a, const InkVertex& b) { return raster<true>(a, b, nullptr, fx{}); }

template <bool Erase>
Rect InkLayer::raster(const InkVertex& va, const InkVertex& vb, const int32_t* surface_depth, fx depth_tolerance) {
  continue_or_begin_stroke(va, vb, Erase);
  if (width_ <= 0 || height_ <= 0) return {};

  Piece s{};
  s.ax = int64_t(va.x.raw) >> 8;
  s.ay = int64_t(va.y.raw) >> 8;
  s.bx = int64_t(vb.x.raw) >> 8;
  s.by = int64_t(vb.y.raw) >> 8;
  s.wa = width_q8(va.width);
  s.wb = width_q8(vb.width);
  if (s.wa == 0 && s.wb == 0) return {};
  s.da = va.depth.raw;
  s.db = vb.depth.raw;
  s.ca = unpack(va.color);
  s.cb = unpack(vb.color);
  if (!Erase && s.ca.a == 0 && s.cb.a == 0) return {};
  set_radii(s);

  // Clip to the layer grown by more than the reach of the ink: the part cut away cannot
  // touch a pixel, and what remains is small enough for the 64-bit arithmetic below.
  {
    const int64_t margin = imax(s.ra, s.rb) + 4 * sub;
    const int64_t x_lo = -margin, x_hi = int64_t(width_) * sub + margin;
    const int64_t y_lo = -margin, y_hi = int64_t(height_) * sub + margin;
    const int64_t dx = s.bx - s.ax, dy = s.by - s.ay;
    int64_t t0 = 0, t1 = t_one;
    if (!clip_edge(-dx, s.ax - x_lo, t0, t1) || !clip_edge(dx, x_hi - s.ax, t0, t1) ||
        !clip_edge(-dy, s.ay - y_lo, t0, t1) || !clip_edge(dy, y_hi - s.ay, t0, t1))
      return {};
    if (t0 > 0 || t1 < t_one) s = sub_piece(s, t0, t1);
  }

  // Every pixel the piece can reach (a pixel more each way than the raster's own reach).
  {
    const int64_t reach = imax(s.ra, s.rb) + half_sub + 4 + sub;
    const Rect piece{int32_t(floor_div(imin(s.ax, s.bx) - reach, sub)), int32_t(floor_div(imin(s.ay, s.by) - reach, sub)),
                     int32_t(floor_div(imax(s.ax, s.bx) + reach, sub) + 1),
                     int32_t(floor_div(imax(s.ay, s.by) + reach, sub) + 1)};
    const Rect held = rect_intersection(piece, Rect{0, row0_, width_, row0_ + rows_});
    if (!held.empty()) cover_rect_ = cover_rect_.empty() ? held : rect_union(cover_rect_, held);
  }
  const Target out{pixels_.data(), stroke_cover_.data(), width_, height_, row0_, rows_, clip_or_all(),
                   Erase ? nullptr : surface_depth, depth_tolerance.raw};
  // The shape's radius is max(width, 1 px) / 2, which is not linear where the width crosses
  // one pixel: split there. Both halves belong to the same stroke, so the seam is invisible.
  if ((s.wa < sub) != (s.wb < sub)) {
    const int64_t t = floor_div((sub - s.wa) * t_one, s.wb - s.wa);
    Piece first = sub_piece(s, 0, t), second = sub_piece(s, t, t_one);
    // The split point is exactly one pixel wide on both sides.
    first.wb = second.wa = sub;
    set_radii(first);
    set_radii(second);
    // The far half first, in its own statement: overlapping pixels of one stroke round
    // differently in the other order, and the arguments of one call have no order (aarch64
    // and x86-64 compilers took them in opposite orders here).
    const Rect far = raster_piece<Erase>(out, second);
    return rect_union(raster_piece<Erase>(out, first), far);
  }
  return raster_piece<Erase>(out, s);
}

void composite(const uint32_t* background, const InkLayer& ink, uint32_t* frame, const Rect& r) {
  const Rect c = rect_intersection(r, Rect{0, ink.row0(), ink.width(), ink.row0() + ink.rows()});
  if (c.empty()) return;
  const Rgba* layer = ink.pixels();
  // As in the raster: rows of a small rectangle are far apart, so fetch them all at once.
  if (c.y1 - c.y0 <= 64 && c.x1 - c.x0 <= 256) {
    for (int32_t y = c.y0; y < c.y1; ++y) {
      for (int32_t x = c.x0; x < c.x1 + 15; x += 16) {
        const size_t i = ink.index(imin(x, c.x1 - 1), y);
        __builtin_prefetch(layer + i, 0);
        __builtin_prefetch(background + i, 0);
        __builtin_prefetch(frame + i, 1);
      }
    }
  }
  for (int32_t y = c.y0; y < c.y1; ++y) {
    const size_t row = ink.index(0, y);
    composite_row(background + row, ink, frame + row, y, c.x0, c.x1);
  }
}

void composite_row(const uint32_t* background, const InkLayer& ink, uint32_t* frame, int y, int x0, int x1) {
  if (!(y >= ink.row0() && y < ink.row0() + ink.rows())) return;
  const Rgba* layer = ink.pixels() + ink.index(0, y);
  x0 = imax(x0, 0);
  x1 = imin(x1, ink.width());
  for (int32_t x = x0; x < x1; ++x) {
    const Rgba p = layer[x];
    const uint32_t a = p >> 24;
    frame[x] = a == 0 ? background[x] : (a == 255 ? p : p + scale255(background[x], 255 - a));
  }
}

}  // namespace furrow
