// Internals shared by the render module's own .cpp files (internal header: nothing outside
// device/render includes it). The reference renderer marches and shades every pixel exactly as
// render_rows does, so the two share the march, the view and the pixel writers declared here.
#pragma once

#include <cstdint>

#include "device/render/render.hpp"

namespace furrow::render_detail {

constexpr fx raw(int32_t r) { return fx::from_raw(r); }
// Half of a non-negative value, rounded down (a shift where fx / 2 would divide).
constexpr fx half_of(fx a) { return fx::from_raw(a.raw >> 1); }
// Pixel centre of integer pixel coordinate i.
constexpr fx pixel_centre(int i) { return raw(int32_t((int64_t(i) << fx::frac_bits) + fx::one_raw / 2)); }

// Unit vector along (x, y, z) given in any common fixed scale, without first rounding the
// components to Q16.16 (rays are formed in Q32 pixel units, where rounding would cost ~1e-4).
vec3 normalize_wide(int64_t x, int64_t y, int64_t z);
void box_corners(const Box& b, vec3 out[8]);
// Inline: the march and the pixel placement call it at every step.
inline vec3 point_at(const Ray& r, fx t) { return r.origin + r.dir * t; }

// Distance the Lipschitz bound proves free of the surface around a point where f > 0:
// f / L rounded down, as a multiply by floor(2^48 / L) (exact for L = 1).
struct SafeDistance {
  explicit SafeDistance(fx lipschitz) : inv_q32((int64_t(1) << 48) / fmax(lipschitz, raw(1)).raw) {}
  fx operator()(fx f) const {
    if (f.raw <= 0) return fx{};
    // f.raw < 2^31, so the product fits while inv_q32 <= 2^32 (L >= 1); smaller bounds drop
    // 16 bits of the reciprocal first, still rounding down.
    const int64_t d = inv_q32 <= (int64_t(1) << 32) ? (int64_t(f.raw) * inv_q32) >> 32
                                                   : (int64_t(f.raw) * (inv_q32 >> 16)) >> 16;
    return raw(d > INT32_MAX ? INT32_MAX : int32_t(d));
  }
  int64_t inv_q32;
};

// The one march, for march() and the renderer. With settle_with_gradient (the renderer) the
// first refinement sample is a value and gradient at the secant estimate; when its Newton step
// is below half the tolerance the landing is the hit and that gradient the normal's
// (has_gradient), otherwise the caller takes the gradient at the hit.
struct SurfaceHit {
  Hit hit;
  bool has_gradient = false;  // `gradient` was found while refining (no separate call needed)
  vec3 gradient{};
};

SurfaceHit march_refined(const Field& field, const SafeDistance& safe_distance, const Ray& r, fx t_min, fx t_max,
                         fx min_step, fx tolerance, bool settle_with_gradient);

// Reciprocals of the image size, so the per-pixel paper tone needs no division.
struct PaperScale {
  PaperScale(int width, int height)
      : w(width), h(height), inv_w((int64_t(1) << 32) / (width > 0 ? width : 1)),
        inv_h((int64_t(1) << 32) / (height > 0 ? height : 1)),
        inv_h1(height > 1 ? (int64_t(1) << 32) / (height - 1) : 0) {}
  int w, h;
  int64_t inv_w, inv_h, inv_h1;
};

// What every pixel of one view needs: the field, the camera, the march settings, the lights.
struct View {
  const Field* field = nullptr;
  const Camera* camera = nullptr;
  Box box{};
  SafeDistance safe_distance{fx::from_int(1)};
  bool perspective = true;
  bool visible = false;           // some of the box is in front of the camera
  fx z_near{}, z_far{};           // depth range of the box (z_near >= 0)
  int rx0 = 0, ry0 = 0, rx1 = 0, ry1 = 0;  // pixels whose rays can meet the box
  MarchTolerances tol{};
  vec3 key{}, fill{};             // world directions towards the lights
  vec3 half{};                    // between the key and the eye (along the view axis)
  // For full tiles of 2 << k pixels: the pixel-centre half diagonal over the focal length
  // (rounded up), and the same for the offset between a parent's axis and a child's.
  fx spread_full[4]{}, child_gap_full[4]{};
  PaperScale paper{1, 1};
  // n / focal (raw), truncated towards zero like the division it replaces (every tile cone
  // needs two): a multiply by the reciprocal, then a correction of the remainder.
  int64_t focal_raw = 1;
  uint64_t inv_focal = 0;  // floor(2^64 / focal_raw), focal_raw > 1
  int64_t focal_div(int64_t n) const {
    if (focal_raw <= 1) return n / focal_raw;
    const uint64_t m = n < 0 ? uint64_t(-n) : uint64_t(n);
    uint64_t q = mul_high_u64(m, inv_focal);
    uint64_t r = m - q * uint64_t(focal_raw);
    while (r >= uint64_t(focal_raw)) { ++q; r -= uint64_t(focal_raw); }
    return n < 0 ? -int64_t(q) : int64_t(q);
  }
};

View make_view(const Field& field, const Camera& camera);
// The buffers are sized to the camera.
bool buffers_fit(const Camera& camera, const SurfaceBuffers& out);
void write_miss(const View& v, SurfaceBuffers& out, int x, int y);
// A pixel whose ray hit the surface (sh.hit.hit): its normal, shade and colour.
void write_hit(const View& v, SurfaceBuffers& out, int x, int y, const Ray& r, const SurfaceHit& sh, RenderStats& s);

}  // namespace furrow::render_detail
