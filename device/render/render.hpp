// Camera, ray marching and the shaded background.
//
// The background is rendered once per view: every pixel gets the depth of the first surface
// hit, the unit normal there and a soft shade, so strokes can later be mapped onto the surface
// and hidden where they fall behind it. Pixel centres are at (x + 1/2, y + 1/2).
//
// Typical use: size a SurfaceBuffers to the camera, call render_rows over all rows (split over
// threads as wanted), then antialias_rows over all rows.
#pragma once

#include <cstdint>
#include <vector>

#include "device/fixed/fixed.hpp"
#include "device/volume/volume.hpp"

namespace furrow {

enum class Projection : uint8_t { orthographic, perspective };

struct Ray {
  vec3 origin;
  vec3 dir;  // unit length
};

struct Projected {
  fx x, y;    // pixels
  fx depth;   // view-space depth along the camera's forward axis
  bool in_front = false;
};

// Image sizes are clamped to [1, camera_max_size] pixels.
inline constexpr int camera_max_size = 16384;

class Camera {
 public:
  // Orbits `target` at `distance`: yaw turns about the world y axis, pitch raises the eye
  // (degrees, given as fx). `view_height` is the world height the image spans at the target.
  static Camera orbit(vec3 target, fx distance, fx yaw_deg, fx pitch_deg, fx view_height, int width,
                      int height, Projection projection);
  // Frames `box` so it fills about 85% of the shorter image side.
  static Camera framing(const Box& box, fx yaw_deg, fx pitch_deg, int width, int height,
                        Projection projection = Projection::perspective);
  // Frames the object itself: starts from the box framing, marches a coarse grid of rays
  // (framing_probe x framing_probe) to find the silhouette's extent on screen, then centres it
  // and scales it to about 85% of the shorter side. A box's corners reach much further than
  // most objects do (a sphere framed by its box fills only about half the image at an oblique
  // angle). Falls back to the box framing when no probe ray hits.
  static Camera framing(const Field& field, fx yaw_deg, fx pitch_deg, int width, int height,
                        Projection projection = Projection::perspective);
  static constexpr int framing_probe = 64;

  Ray ray(fx px, fx py) const;
  Projected project(const vec3& p) const;
  // Depth of a point at parameter t along ray(px, py).
  fx depth_of(const Ray& r, fx t) const { return dot(r.dir, forward_) * t; }

  int width() const { return width_; }
  int height() const { return height_; }
  vec3 eye() const { return eye_; }
  vec3 forward() const { return forward_; }
  vec3 right() const { return right_; }
  vec3 up() const { return up_; }
  Projection projection() const { return projection_; }
  // World size of one pixel at depth d (constant for orthographic). Inline: the renderer asks
  // for it at every placed pixel and every edge-pass pixel.
  fx pixel_size_at(fx depth) const {
    return projection_ == Projection::orthographic ? fx::from_int(1) / focal_ : fmax(depth, fx{}) / focal_;
  }
  // Perspective: focal length in pixels; orthographic: pixels per world unit.
  fx focal() const { return focal_; }

 private:
  vec3 eye_{}, forward_{}, right_{}, up_{};
  // Kept as pixels (not as a world size per pixel, which would be ~40 raw units at 1080p and
  // lose 2% to rounding); rays and projections are formed in 64-bit pixel units from it.
  fx focal_{};
  int width_ = 0, height_ = 0;
  Projection projection_ = Projection::perspective;
};

struct Hit {
  bool hit = false;
  fx t{};       // distance along the ray
  vec3 point{};
  int steps = 0;  // field evaluations spent on this ray
  int refine_steps = 0;  // of those, spent refining the crossing once it was bracketed
};

// Marches `r` from t_min to t_max in steps of f / L + min_step (the Lipschitz bound proves the
// first f / L of each step empty), then refines the first sign change by secant and bisection
// steps to `tolerance`: no surface lies in front of the hit but slivers thinner than min_step.
// A ray that starts inside (f <= 0 at t_min) hits at t_min; one that needs more than
// march_max_evaluations evaluations is reported as a miss.
Hit march(const Field& field, const Ray& r, fx t_min, fx t_max, fx min_step, fx tolerance);
inline constexpr int march_max_evaluations = 4096;
// Slab test against a box; false when the ray misses it (or the box is behind the origin).
// t_near is clamped to 0 when the origin is inside the box.
bool ray_box(const Ray& r, const Box& b, fx& t_near, fx& t_far);

inline constexpr int32_t depth_none = INT32_MAX;

// Per-pixel results of rendering one view of width x height pixels. Row-major, for the rows held:
// all of them after resize(), or only rows [row0, row0 + rows) after resize_rows(), so a frame
// can be drawn band by band in memory bounded by a band. Either way a row holds the same values.
//
// depth, shade and sheen are always held, and are all the shaded picture needs (background_row
// makes it from them and the pixel's position). normal and background are held only when asked
// for: the edge pass reads normals and writes background; a canvas keeps neither (6 bytes a
// pixel instead of 19).
struct SurfaceBuffers {
  int width = 0, height = 0;  // the image
  int row0 = 0, rows = 0;     // the rows held
  bool with_normals = true;     // set before resize: hold `normal`
  bool with_background = true;  // set before resize: hold `background`
  std::vector<int32_t> depth;      // fx raw view depth, depth_none where the ray misses
  std::vector<int16_t> normal;     // 3 per pixel, unit normal in Q1.14 (with_normals)
  std::vector<uint8_t> shade;      // 0..255 light intensity
  std::vector<uint8_t> sheen;      // the soft highlight, 0..255/256 of the way to white (0 on misses)
  std::vector<uint32_t> background;  // 0xFFRRGGBB shaded picture (with_background)

  void resize(int w, int h) { resize_rows(w, h, 0, h); }
  // Holds `count` rows from `first` (both clamped into the image).
  // Allocates only when the held size grows, so moving a window of one size never allocates.
  void resize_rows(int w, int h, int first, int count);
  bool holds(int y) const { return y >= row0 && y < row0 + rows; }
  size_t index(int x, int y) const { return size_t(y - row0) * size_t(width) + size_t(x); }
  fx depth_at(int x, int y) const { return fx::from_raw(depth[index(x, y)]); }
  // The shaded picture of pixels [x0, x1) of row y (a row held) into out[x0..x1): the paper
  // where the ray missed, the lit object elsewhere; what render_rows writes to `background`.
  void background_row(int y, int x0, int x1, uint32_t* out) const;
};

// Counters are added to (not reset), so each thread keeps its own RenderStats.
struct RenderStats {
  // Field::value calls made by the renderer itself (a value_gradient sample that also refined
  // a hit counts here only when the hit needed more samples after it).
  uint64_t field_evaluations = 0;
  uint64_t rays = 0;               // per-pixel rays marched
  uint64_t hits = 0;               // pixels that show the surface
  uint64_t gradients = 0;          // normals written (one per hit: the field's gradient or a mean of its neighbours')
  // Of the hits, those placed between lattice pixels rather than marched.
  uint64_t interpolated = 0;
  // Of field_evaluations: those spent by the tile cones, and those spent refining hits
  // after the sign change was found (the rest step along the pixel rays or place pixels).
  uint64_t cone_evaluations = 0;
  uint64_t refine_evaluations = 0;

  RenderStats& operator+=(const RenderStats& o) {
    field_evaluations += o.field_evaluations;
    rays += o.rays;
    hits += o.hits;
    gradients += o.gradients;
    interpolated += o.interpolated;
    cone_evaluations += o.cone_evaluations;
    refine_evaluations += o.refine_evaluations;
    return *this;
  }
};

// Renders rows [row_begin, row_end) of the view; disjoint row ranges may run on different
// threads at once. The result does not depend on how rows are split.
// `out` must already be sized to the camera (out.resize(camera.width(), camera.height()), or
// resize_rows for a window of rows); otherwise nothing is written and the result is false. Rows
// outside the rows held are ignored.
// The field is evaluated up to the box's far depth, at some points a little outside the box,
// where its Lipschitz bound must still hold.
//
// Cones over tiles skip empty space; a sparse lattice of pixels is marched as march() does, and
// a pixel between neighbours that agree is placed on the surface by Newton steps instead (a
// feature narrower than their spacing that all of them miss, in front of a smooth patch, is not
// seen). docs/performance/render.md describes the method.
//
// The background is a warm paper tone (a gentle vertical gradient, a faint grain) with the
// object lit softly in light tones from the upper left; `shade` is that light (0 on misses).
bool render_rows(const Field& field, const Camera& camera, SurfaceBuffers& out, int row_begin, int row_end,
                 RenderStats* stats = nullptr);
// The unaccelerated reference: every pixel marches its own ray from the box entry to the box
// exit with the same per-pixel march (steps, refinement, normal) and shading. For tests and
// benchmarks.
bool render_rows_reference(const Field& field, const Camera& camera, SurfaceBuffers& out, int row_begin,
                           int row_end, RenderStats* stats = nullptr);

// Softens the background's silhouettes and occlusion edges in rows [row_begin, row_end) of
// buffers that hold the whole image (false otherwise): a
// pixel whose 4-neighbour differs in showing the surface (or shows it much nearer or farther)
// gets a 3x3 tent filter of the colours around it (no field evaluations). Run it after
// render_rows has filled every row: it reads depth, normal and shade of the neighbouring rows
// and writes only `background` in its own rows, so disjoint row ranges may again run on
// different threads, and any split gives the same pixels. The buffers must hold normals and
// the background.
bool antialias_rows(const Field& field, const Camera& camera, SurfaceBuffers& out, int row_begin, int row_end);

// The march() settings render_rows uses for a view: min_step half and tolerance a sixteenth of
// the pixel footprint at the depth of the box centre (a sliver thinner than half a pixel may
// be stepped over; hits are refined to a small fraction of a pixel). min_step sets the cost of
// rays grazing a rim; a whole pixel would lose thin features seen at a grazing angle.
struct MarchTolerances {
  fx min_step, tolerance;
};
MarchTolerances render_tolerances(const Field& field, const Camera& camera);

// Rows are rendered in bands of this many (coherence works inside a band).
inline constexpr int render_band_rows = 16;

}  // namespace furrow
