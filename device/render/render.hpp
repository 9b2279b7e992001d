// Camera, ray marching and the shaded background.
//
// The background is rendered once per view: every pixel gets the depth of the first surface
// hit, the unit normal there and a soft shade, so strokes can later be mapped onto the surface
// and hidden where they fall behind it. Pixel centres are at (x + 1/2, y + 1/2).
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

class Camera {
 public:
  // Orbits `target` at `distance`: yaw turns about the world y axis, pitch raises the eye
  // (degrees, given as fx). `view_height` is the world height the image spans at the target.
  static Camera orbit(vec3 target, fx distance, fx yaw_deg, fx pitch_deg, fx view_height, int width,
                      int height, Projection projection);
  // Frames `box` so it fills about 85% of the shorter image side.
  static Camera framing(const Box& box, fx yaw_deg, fx pitch_deg, int width, int height,
                        Projection projection = Projection::perspective);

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
  // World size of one pixel at depth d (constant for orthographic).
  fx pixel_size_at(fx depth) const;

 private:
  vec3 eye_{}, forward_{}, right_{}, up_{};
  fx scale_{};  // perspective: tan(fov/2) / (height/2); orthographic: world units per pixel
  int width_ = 0, height_ = 0;
  Projection projection_ = Projection::perspective;
};

struct Hit {
  bool hit = false;
  fx t{};       // distance along the ray
  vec3 point{};
  int steps = 0;
};

// Marches `r` from t_min to t_max with steps of f / L (at least `min_step`), then refines the
// first sign change by bisection to `tolerance`.
Hit march(const Field& field, const Ray& r, fx t_min, fx t_max, fx min_step, fx tolerance);
// Slab test against a box; false when the ray misses it.
bool ray_box(const Ray& r, const Box& b, fx& t_near, fx& t_far);

inline constexpr int32_t depth_none = INT32_MAX;

// Per-pixel results of rendering one view. Row-major, width * height each.
struct SurfaceBuffers {
  int width = 0, height = 0;
  std::vector<int32_t> depth;      // fx raw view depth, depth_none where the ray misses
  std::vector<int16_t> normal;     // 3 per pixel, unit normal in Q1.14
  std::vector<uint8_t> shade;      // 0..255 light intensity
  std::vector<uint32_t> background;  // 0xAARRGGBB shaded picture

  void resize(int w, int h);
  fx depth_at(int x, int y) const { return fx::from_raw(depth[size_t(y) * width + x]); }
};

struct RenderStats {
  uint64_t field_evaluations = 0;
  uint64_t rays = 0;
};

// Renders rows [row_begin, row_end) of the view; disjoint row ranges may run on different
// threads at once. The result does not depend on how rows are split.
void render_rows(const Field& field, const Camera& camera, SurfaceBuffers& out, int row_begin, int row_end,
                 RenderStats* stats = nullptr);

// Rows are rendered in bands of this many (coherence works inside a band).
inline constexpr int render_band_rows = 8;

}  // namespace furrow
