// The canvas: one object in one view, with its background, its ink and the strokes on it.
//
// Strokes arrive as screen points. Each is cast onto the object; consecutive hits are joined
// along the surface (midpoints settled by the locator) so a stroke follows the object rather
// than cutting through it, and the pen lifts where the normal turns too fast (a silhouette) or
// the pen leaves the object. The resulting skeleton (3D points and normals) is kept, projected
// and rasterised into the ink layer, and the touched pixels are composited and marked dirty.
//
// A banded canvas (CanvasLimits::band_rows) holds only one band of rows of every buffer, so a
// frame needs memory for a band rather than for the frame (a microcontroller's): what is drawn
// is kept as ink steps instead of pixels, the background rows a stroke needs are rendered when
// it needs them, and the finished frame is made band by band (render_band), each band's pixels
// the same as the whole-frame canvas's.
//
// All storage is allocated by the constructor; drawing never allocates.
#pragma once

#include <cstddef>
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
  // 0: the canvas holds whole frames. N > 0: it holds N rows at a time (a multiple of
  // render_band_rows renders fastest) and the frame is made band by band by render_band().
  int band_rows = 0;
  // A banded canvas keeps what is drawn as ink steps (a skeleton point, or a stroke's start;
  // 24 bytes each) and lays them again on every band; steps beyond this many are dropped, and
  // counted by ink_steps_dropped().
  int max_ink_steps = 4096;
};

// One step of what was drawn, in the order it was drawn: a stroke begins, the pen moves to a
// point without drawing, or draws (or erases) from the previous point to this one.
enum class InkOp : uint8_t { begin_stroke, move, draw, erase };
struct InkStep {
  InkVertex at;
  InkOp op;
};

// FNV-1a 64 over pixels taken as little-endian 32-bit 0xAARRGGBB values, in the order added:
// rows may be added as they are finished (a band at a time), which gives the same value as
// adding the whole frame at once, on every machine whatever its byte order.
class FrameHash {
 public:
  void add(const uint32_t* pixels, size_t count);
  uint64_t value() const { return h_; }

 private:
  uint64_t h_ = 0xcbf29ce484222325ull;
};

class Canvas {
 public:
  Canvas(const Field& field, const Camera& camera, const CanvasLimits& limits = {});

  const Field& field() const { return *field_; }
  const Camera& camera() const { return camera_; }
  int width() const { return camera_.width(); }
  int height() const { return camera_.height(); }

  // Background rendering of a whole-frame canvas, split in rows so the host can spread it over
  // threads.
  void render_background_rows(int row_begin, int row_end, RenderStats* stats = nullptr);
  // After all rows: composes the whole frame and marks it dirty.
  void finish_background();
  // Composes rows [row_begin, row_end) of the frame from the background rendered there so far
  // and the ink (a background in progress, shown as its rows finish); marks nothing dirty.
  void compose_rows(int row_begin, int row_end);

  bool banded() const { return band_rows_ > 0; }
  int band_rows() const { return banded() ? band_rows_ : height(); }
  int band_count() const { return (height() + band_rows() - 1) / band_rows(); }
  // A banded canvas: renders the background of band `band` (rows band * band_rows() on), lays
  // every ink step on it and composes it; returns its rows (empty for a whole-frame canvas or a
  // band outside the frame). frame_row() then gives them.
  Rect render_band(int band, RenderStats* stats = nullptr);
  // Ink steps a banded canvas keeps, and those it could not keep (max_ink_steps): the latter
  // are missing from its frame.
  int ink_steps() const { return int(steps_.size()); }
  int ink_steps_dropped() const { return steps_dropped_; }
  // Bands of background a banded canvas has rendered so far: one per band of the frame, plus
  // those that strokes, picks and object_box() needed before.
  int bands_rendered() const { return bands_rendered_; }

  // What the background shows at pixel (x, y) inside the frame: the view depth (depth_none
  // off the object) and the light (0..255). A banded canvas renders the band that holds the
  // row when it does not hold it already.
  fx surface_depth(int x, int y) const;
  uint8_t surface_shade(int x, int y) const;
  // The smallest rectangle holding every pixel that shows the object (empty when none does).
  // A banded canvas renders every band once to find it, the first time it is asked.
  Rect object_box() const;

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
  // A whole-frame canvas: removes the ink inside r only; the next flush() composites r and
  // marks it dirty.
  void clear_ink(const Rect& r);
  // A whole-frame canvas: until unclip_ink(), ink lands only inside r, each pixel there as it
  // would unclipped (a region laid again after clear_ink(r)).
  void clip_ink(const Rect& r) { ink_.clip(r); }
  void unclip_ink() { ink_.unclip(); }
  // Forgets the skeleton points kept after the first `count` (ink laid again whose own
  // skeleton is kept elsewhere).
  void keep_skeleton(int count) {
    if (count >= 0 && size_t(count) < skeleton_.size()) skeleton_.erase(skeleton_.begin() + count, skeleton_.end());
  }
  // Turns to another view of the same size (a different size is ignored): the ink and the
  // skeleton go (strokes are laid again from their own skeletons); the background must be
  // rendered again before finish_background.
  void set_camera(const Camera& camera);
  // Another object seen through `camera` (of the same size): as set_camera, and the background
  // must be rendered again. `field` must outlive the canvas.
  void set_scene(const Field& field, const Camera& camera);

  // The frame: a whole-frame canvas holds all of it, a banded one the band last rendered.
  const uint32_t* framebuffer() const { return frame_.data(); }
  // Row y of the frame (held by the canvas: any row of a whole-frame canvas, a row of the band
  // last rendered by a banded one).
  const uint32_t* frame_row(int y) const { return frame_.data() + ink_.index(0, y); }
  // The background buffers: the whole frame, or the band a banded canvas holds; without
  // normals and without the shaded picture (SurfaceBuffers::background_row makes it).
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
  InkVertex vertex(const Sample& s) const;
  // A whole-frame canvas lays the step at once, a banded one keeps it.
  void record(InkOp op, const InkVertex& at);
  // Lays one step on the ink layer; returns the pixels it changed.
  Rect apply(const InkStep& step);
  // frame = ink over the background, inside r (clipped to the rows held).
  void compose(const Rect& r);
  // A banded canvas: the band holding row y is rendered and held.
  void hold_row(int y, RenderStats* stats = nullptr) const;

  const Field* field_;
  Camera camera_;
  CanvasLimits limits_;
  int band_rows_ = 0;
  // A banded canvas renders background rows on demand (a cache of what render_rows gives them).
  mutable SurfaceBuffers surface_;
  mutable bool surface_rendered_ = false;  // banded: the rows surface_ holds are rendered
  mutable int bands_rendered_ = 0;
  mutable Rect object_box_{};
  mutable bool object_box_known_ = false;  // banded: object_box_ was found
  InkLayer ink_;
  std::vector<uint32_t> frame_;
  std::vector<uint32_t> background_row_;  // one row of the shaded background, for compose()
  DirtyRects dirty_;
  std::vector<SkeletonPoint> skeleton_;
  std::vector<InkStep> steps_;  // banded: everything drawn since the last clear_ink()
  int steps_dropped_ = 0;
  InkVertex pen_{};  // where the ink's pen is: the last step's point

  PenStyle style_{};
  bool in_stroke_ = false;
  bool have_last_ = false;
  Sample last_{};
  Rect pending_{};  // pixels drawn since the last flush()
};

}  // namespace furrow
