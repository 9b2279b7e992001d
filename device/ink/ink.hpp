// Ink: what visitors paint, kept apart from the background so either can change alone.
//
// Segments are antialiased capsules with per-vertex width and colour. Each pixel of a segment
// carries an interpolated view depth and is dropped where the surface is nearer than that
// depth by more than a tolerance, so ink on the far side of the object stays hidden.
// Every drawing call reports the pixels it touched as a rectangle for the dirty tracker.
//
// The raster, exactly (pixel centres at (x + 1/2, y + 1/2)):
// - Shape: the union of discs along a -> b whose centre and radius move linearly from the ends
//   (radius = width / 2), i.e. the convex hull of the two end discs, so caps are round and a
//   polyline joins without gaps whatever the widths. Coverage = clamp(1/2 - signed distance of
//   the pixel centre to that shape, 0, 1): exact box-filter area along straight edges, one
//   pixel of antialiasing, nothing beyond width/2 + 1/2 from the axis.
// - Widths below one pixel draw a one-pixel-wide line whose coverage is scaled by the width,
//   so the ink per unit length stays proportional to the width and a thin line fades instead
//   of breaking up. Widths are clamped to [0, max_width].
// - Colour, depth and width are interpolated by the projection of the pixel centre on a -> b.
// - Depth: with a depth buffer, a pixel is drawn only where there is a surface
//   (depth != INT32_MAX: strokes live on the object) and the surface is not nearer than the
//   ink by more than the tolerance (hidden where surface < ink - tolerance). Without one
//   (nullptr) every pixel is drawn.
// - Blending: a stroke is laid once. Within one stroke every pixel keeps the largest coverage
//   any of its segments gave it (ink over what was under the stroke, at that coverage), so
//   joints, overlapping pieces and a stroke crossing itself do not darken; a new stroke is
//   laid "over" the ink already there. The eraser works the same way: within one erase stroke
//   a pixel is multiplied by (1 - largest eraser coverage), so eraser joints do not erase more.
//   A stroke is the run of segments since begin_stroke() in which each segment starts exactly
//   where the previous one ended (same x and y) with the same tool; a segment that starts
//   elsewhere, or switches between ink and eraser, begins a new stroke by itself.
// - Everything is integer arithmetic; coordinates anywhere in the fx range are clipped
//   before rasterising, so results do not depend on how far off the layer a segment reaches.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "device/fixed/fixed.hpp"

namespace furrow {

// Half-open pixel rectangle [x0, x1) x [y0, y1).
struct Rect {
  int32_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  constexpr bool empty() const { return x1 <= x0 || y1 <= y0; }
  constexpr int64_t area() const { return empty() ? 0 : int64_t(x1 - x0) * (y1 - y0); }
  friend constexpr bool operator==(const Rect&, const Rect&) = default;
};
Rect rect_union(const Rect& a, const Rect& b);
Rect rect_intersection(const Rect& a, const Rect& b);

// Keeps at most `capacity` rectangles. A new rectangle that overlaps or touches one already
// held is merged with it (and merging repeats while merged rectangles overlap others); when the
// list is full, the pair whose union wastes the least area is merged. "Touches" means sharing
// a piece of border; rectangles meeting only at a corner stay apart. Rectangles held never
// overlap, and together they cover every rectangle added since clear(). Empty ones are ignored.
class DirtyRects {
 public:
  static constexpr int capacity = 32;
  void add(const Rect& r);
  void add_all(int width, int height) { clear(); add({0, 0, width, height}); }
  void clear() { count_ = 0; }
  int size() const { return count_; }
  const Rect& operator[](int i) const { return rects_[i]; }
  const Rect* begin() const { return rects_; }
  const Rect* end() const { return rects_ + count_; }
  int64_t area() const;  // sum of areas (rectangles held never overlap)
 private:
  void merge_cascade(int index);
  void remove(int index);
  Rect rects_[capacity + 1];  // one spare: a new rectangle goes in before a pair is merged
  int count_ = 0;
};

// 0xAARRGGBB with premultiplied colour.
using Rgba = uint32_t;

struct InkVertex {
  fx x, y;     // pixels
  fx depth;    // view depth of the skeleton point
  fx width;    // full width in pixels
  Rgba color;  // straight (not premultiplied) 0xAARRGGBB
};

class InkLayer {
 public:
  static constexpr fx max_width = fx::from_int(16384);

  // Allocates (the only allocation) and clears. Sides are clamped to [0, 16384].
  void resize(int width, int height) { resize_rows(width, height, 0, height); }
  // A width x height layer of which only `count` rows from `first` are held (both clamped into
  // the layer): every segment is clipped and covers pixels exactly as on the whole layer, and
  // the rows held receive the same values; the rest are not kept. Allocates only when the held
  // size grows; clears.
  void resize_rows(int width, int height, int first, int count);
  void clear();
  // Clears the pixels inside r only.
  void clear_rect(const Rect& r);
  // Until unclip(), segments change only pixels inside r; each pixel inside gets exactly the
  // value it gets unclipped (laying again a region of the picture).
  void clip(const Rect& r);
  void unclip() { clipped_ = false; }
  int width() const { return width_; }
  int height() const { return height_; }
  int row0() const { return row0_; }
  int rows() const { return rows_; }
  // The rows held, row-major.
  const Rgba* pixels() const { return pixels_.data(); }
  size_t index(int x, int y) const { return size_t(y - row0_) * size_t(width_) + size_t(x); }
  Rgba at(int x, int y) const { return pixels_[index(x, y)]; }

  // The next segment starts a new stroke even if it begins where the last one ended.
  void begin_stroke() { stroke_open_ = false; }

  // Draws the capsule from a to b over `surface_depth` (a value per pixel held, in the same
  // order, fx raw, INT32_MAX where there is no surface; nullptr draws without the test). Returns
  // the rectangle of pixels whose value changed (clipped to the rows held; empty if none did).
  Rect draw_segment(const InkVertex& a, const InkVertex& b, const int32_t* surface_depth,
                    fx depth_tolerance);
  // Removes ink inside the capsule (the eraser: widths as for drawing, colour and depth
  // unused, full strength in the core, antialiased edges). Returns the changed rectangle.
  Rect erase_segment(const InkVertex& a, const InkVertex& b);

 private:
  template <bool Erase>
  Rect raster(const InkVertex& a, const InkVertex& b, const int32_t* surface_depth, fx depth_tolerance);
  void continue_or_begin_stroke(const InkVertex& a, const InkVertex& b, bool erase);
  Rect clip_or_all() const;
  void forget_stroke_cover();
  int width_ = 0, height_ = 0;
  int row0_ = 0, rows_ = 0;
  std::vector<Rgba> pixels_;
  // Per pixel: the largest coverage (0..255) the stroke being laid gave it; 0 everywhere else
  // (cleared inside cover_rect_ when a stroke begins).
  std::vector<uint8_t> stroke_cover_;
  Rect cover_rect_{};  // where the stroke being laid may have set coverage
  bool stroke_open_ = false;
  bool stroke_erases_ = false;
  bool clipped_ = false;
  Rect clip_{};
  fx stroke_end_x_{}, stroke_end_y_{};
};

// frame = ink over background, inside r (clipped to the rows the layer holds) only; pixels
// outside r are not written. background, frame: the rows the layer holds, 0xAARRGGBB.
void composite(const uint32_t* background, const InkLayer& ink, uint32_t* frame, const Rect& r);
// The same for pixels [x0, x1) of row y (a row the layer holds): background and frame are that
// row's pixels, indexed by x.
void composite_row(const uint32_t* background, const InkLayer& ink, uint32_t* frame, int y, int x0, int x1);

}  // namespace furrow
