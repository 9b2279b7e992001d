// The canvas: one object in one view, with its background, its ink and the strokes on it.
//
// Strokes arrive as screen points. Each is cast onto the object; consecutive hits are joined
// along the surface (midpoints settled by the locator) so a stroke follows the object rather
// than cutting through it, and the pen lifts where the normal turns too fast (a silhouette) or
// the pen leaves the object. The resulting skeleton (3D points and normals) is kept, projected
// and rasterised into the ink layer, and the touched pixels are composited and marked dirty.
//
// All storage is allocated by the constructor; drawing never allocates.
#pragma once

#include <cstdint>
#include <vector>

#include "device/fixed/fixed.hpp"
#include "device/ink/ink.hpp"
#include "device/render/render.hpp"
#include "device/volume/volume.hpp"

namespace furrow {

struct PenStyle {
  Rgba color = 0xff2b2f3a;
  fx min_width = fx::ratio(6, 10);  // pixels at zero pressure
  fx max_width = fx::from_int(5);   // pixels at full pressure
  bool eraser = false;
};

struct SkeletonPoint {
  vec3 point;
  vec3 normal;
  fx pressure;
  bool pen_down;  // false: the pen lifts between the previous point and this one
};

struct CanvasLimits {
  int max_skeleton_points = 1 << 20;
  // Joining two hits: subdivide until pieces are shorter than this many pixels (projected).
  int join_max_pixels = 3;
  int join_max_depth = 7;  // at most 2^7 pieces between two pen samples
  // Pen lifts when consecutive normals differ by more than this angle (cosine, fx).
  fx lift_cos = fx::ratio(1, 4);
};

class Canvas {
 public:
  Canvas(const Field& field, const Camera& camera, const CanvasLimits& limits = {});

  const Field& field() const { return field_; }
  const Camera& camera() const { return camera_; }
  int width() const { return camera_.width(); }
  int height() const { return camera_.height(); }

  // Background rendering, split in rows so the host can spread it over threads.
  void render_background_rows(int row_begin, int row_end, RenderStats* stats = nullptr);
  // After all rows: composes the whole frame and marks it dirty.
  void finish_background();

  void stroke_begin(const PenStyle& style);
  // px, py in pixels; pressure in [0, 1].
  void stroke_to(fx px, fx py, fx pressure);
  void stroke_end();
  bool in_stroke() const { return in_stroke_; }

  // Paths whose points are already on the surface (the turtle's steps): no casting, the same
  // joining of skeleton, raster and depth test. `drawn` false lifts the pen before `point`.
  // `color` 0 inks in the style's colour, anything else in its own (a tone per point).
  void path_begin(const PenStyle& style);
  void path_to(const vec3& point, const vec3& normal, bool drawn, fx pressure, Rgba color = 0);
  // Composites what was drawn since the last flush, marks it dirty and returns it
  // (stroke_to flushes by itself).
  Rect flush();

  // The surface point and unit normal seen through pixel position (px, py); false off the object.
  bool pick(fx px, fx py, vec3& point, vec3& normal) const;

  // Removes all ink (the background stays); marks the frame dirty.
  void clear_ink();

  const uint32_t* framebuffer() const { return frame_.data(); }
  const SurfaceBuffers& surface() const { return surface_; }
  const InkLayer& ink() const { return ink_; }
  DirtyRects& dirty() { return dirty_; }
  const std::vector<SkeletonPoint>& skeleton() const { return skeleton_; }
  int skeleton_size() const { return int(skeleton_.size()); }

 private:
  struct Sample {
    bool on_surface = false;
    vec3 point{}, normal{};
    fx pressure{};
    Projected screen{};
    Rgba color = 0;  // 0: the style's
  };
  bool cast(fx px, fx py, Sample& out) const;
  void join(const Sample& a, const Sample& b, int depth);
  void emit(const Sample& s, bool pen_down);
  void draw_piece(const Sample& a, const Sample& b);
  InkVertex vertex(const Sample& s) const;

  const Field& field_;
  Camera camera_;
  CanvasLimits limits_;
  SurfaceBuffers surface_;
  InkLayer ink_;
  std::vector<uint32_t> frame_;
  DirtyRects dirty_;
  std::vector<SkeletonPoint> skeleton_;

  PenStyle style_{};
  bool in_stroke_ = false;
  bool have_last_ = false;
  Sample last_{};
  Sample last_drawn_{};
  Rect pending_{};  // pixels drawn since the last flush()
};

}  // namespace furrow
