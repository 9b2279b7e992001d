// Ink: what visitors paint, kept apart from the background so either can change alone.
//
// Segments are antialiased capsules with per-vertex width and colour. Each pixel of a segment
// carries an interpolated view depth and is dropped where the surface is nearer than that
// depth by more than a tolerance, so ink on the far side of the object stays hidden.
// Every drawing call reports the pixels it touched as a rectangle for the dirty tracker.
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
// list is full, the pair whose union wastes the least area is merged.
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
  Rect rects_[capacity];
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
  void resize(int width, int height);
  void clear();
  int width() const { return width_; }
  int height() const { return height_; }
  const Rgba* pixels() const { return pixels_.data(); }
  Rgba at(int x, int y) const { return pixels_[size_t(y) * width_ + x]; }

  // Draws the capsule from a to b over `surface_depth` (fx raw per pixel, INT32_MAX where
  // there is no surface; nullptr draws without the test). Returns the touched rectangle.
  Rect draw_segment(const InkVertex& a, const InkVertex& b, const int32_t* surface_depth,
                    fx depth_tolerance);
  // Removes ink inside a capsule (the eraser). Returns the touched rectangle.
  Rect erase_segment(const InkVertex& a, const InkVertex& b);

 private:
  template <bool Erase>
  Rect raster(const InkVertex& a, const InkVertex& b, const int32_t* surface_depth, fx depth_tolerance);
  int width_ = 0, height_ = 0;
  std::vector<Rgba> pixels_;
};

// frame = background over which ink is laid, inside r only.
void composite(const uint32_t* background, const InkLayer& ink, uint32_t* frame, const Rect& r);

}  // namespace furrow
