// The camera: orbit and framing, pixel rays, projection.
#include "device/render/render.hpp"
#include "device/render/render_internal.hpp"

namespace furrow {
using namespace render_detail;
namespace {

// n / d rounded to nearest, d > 0.
constexpr int64_t round_div(int64_t n, int64_t d) { return n >= 0 ? (n + d / 2) / d : -((-n + d / 2) / d); }

fx deg_to_rad(fx deg) {
  // deg * pi / 180 with pi in Q30: the product stays below 2^63 for every fx.
  return fx::saturate(round_div(int64_t(deg.raw) * q30_pi, int64_t(180) << 30));
}

// 2^30 / sqrt(m) for m = (i + 1024.5) / 1024 in [1, 4): a start accurate to about 12 bits,
// which one Newton step takes to about 23.
struct RsqrtSeeds {
  uint32_t v[3072];
  constexpr RsqrtSeeds() : v{} {
    for (int i = 0; i < 3072; ++i) v[i] = uint32_t((uint64_t(1) << 55) / isqrt64_bitwise(uint64_t(2 * i + 2049) << 39));
  }
};
constexpr RsqrtSeeds rsqrt_seeds{};

}  // namespace

// Every ray and every normal goes through here, so 1/|v| comes from a Newton step on the
// reciprocal square root (multiplies only) instead of a square root and a division.
vec3 render_detail::normalize_wide(int64_t x, int64_t y, int64_t z) {
  auto mag = [](int64_t v) { return uint64_t(v < 0 ? -v : v); };
  uint64_t m = mag(x);
  if (mag(y) > m) m = mag(y);
  if (mag(z) > m) m = mag(z);
  if (m == 0) return {};
  // Largest component into [2^29, 2^30): the squares then sum below 2^62.
  const int shift = 29 - (63 - __builtin_clzll(m));
  if (shift >= 0) {
    x *= int64_t(1) << shift; y *= int64_t(1) << shift; z *= int64_t(1) << shift;
  } else {
    x >>= -shift; y >>= -shift; z >>= -shift;
  }
  const uint64_t sum = uint64_t(x * x + y * y + z * z);  // in [2^58, 3 * 2^60)
  // sum << even = M * 2^32 with M in [2^30, 2^32) (Q30 in [1, 4)); Y = 2^30 / sqrt(M / 2^30).
  const int even = __builtin_clzll(sum) & ~1;
  const int64_t mq = int64_t((sum << even) >> 32);
  int64_t yq = rsqrt_seeds.v[(mq >> 20) - 1024];
  const int64_t y2 = (yq * yq) >> 30;
  const int64_t my2 = (mq * y2) >> 30;
  yq = (yq * ((int64_t(3) << 30) - my2)) >> 31;
  // c / sqrt(sum) in Q16 = c * Y * 2^(even / 2 - 45).
  const int down = 45 - even / 2;
  auto scale = [yq, down](int64_t c) {
    const int64_t p = c * yq;
    const int64_t half = int64_t(1) << (down - 1);
    return raw(int32_t(p >= 0 ? (p + half) >> down : -((-p + half) >> down)));
  };
  return {scale(x), scale(y), scale(z)};
}

void render_detail::box_corners(const Box& b, vec3 out[8]) {
  for (int i = 0; i < 8; ++i)
    out[i] = {(i & 1) ? b.hi.x : b.lo.x, (i & 2) ? b.hi.y : b.lo.y, (i & 4) ? b.hi.z : b.lo.z};
}

Camera Camera::orbit(vec3 target, fx distance, fx yaw_deg, fx pitch_deg, fx view_height, int width,
                     int height, Projection projection) {
  Camera c;
  auto clamp_size = [](int v) { return v < 1 ? 1 : (v > camera_max_size ? camera_max_size : v); };
  c.width_ = clamp_size(width);
  c.height_ = clamp_size(height);
  c.projection_ = projection;
  distance = fmax(distance, fx::ratio(1, 256));
  view_height = fmax(view_height, fx::ratio(1, 4096));
  fx sy, cy, sp, cp;
  sincos(deg_to_rad(yaw_deg), sy, cy);
  sincos(deg_to_rad(pitch_deg), sp, cp);
  // Yaw 0, pitch 0 looks down -z from +z. Right comes from the yaw alone, so it stays defined
  // when the eye is straight above or below the target.
  c.forward_ = normalize(vec3{-(cp * sy), -sp, -(cp * cy)});
  c.right_ = normalize(vec3{cy, fx{}, -sy});
  c.up_ = normalize(cross(c.right_, c.forward_));
  c.eye_ = target - c.forward_ * distance;
  const int64_t focal = projection == Projection::perspective
                            ? round_div(int64_t(distance.raw) * c.height_ * fx::one_raw, view_height.raw)
                            : round_div(int64_t(c.height_) << (2 * fx::frac_bits), view_height.raw);
  c.focal_ = raw(int32_t(focal < 1 ? 1 : (focal > INT32_MAX ? INT32_MAX : focal)));
  return c;
}

namespace {
struct Framing {
  vec3 target;
  fx distance, view_height;
};

// Orbit parameters that fit the box's corners into 85% of the shorter side.
Framing frame_box(const Box& box, fx yaw_deg, fx pitch_deg, int width, int height, Projection projection) {
  const vec3 centre = box.center();
  const fx radius = fmax(length(box.hi - box.lo) / 2, fx::ratio(1, 256));
  const fx distance = radius * 3;
  const Camera probe = Camera::orbit(centre, distance, yaw_deg, pitch_deg, fx::from_int(1), width, height, projection);
  // Largest half extent of the box corners on screen: world units (orthographic) or the
  // tangent of the angle off the view axis (perspective; every corner is at least 2r deep).
  vec3 corners[8];
  box_corners(box, corners);
  fx extent = fx::ratio(1, 4096);
  for (const vec3& k : corners) {
    const vec3 d = k - probe.eye();
    const fx side = fmax(fabs(dot(d, probe.right())), fabs(dot(d, probe.up())));
    extent = fmax(extent, projection == Projection::perspective ? side / dot(d, probe.forward()) : side);
  }
  const int shorter = probe.width() < probe.height() ? probe.width() : probe.height();
  const fx half_pixels = fx::from_int(shorter) * fx::ratio(85, 200);
  fx view_height = extent * probe.height() / half_pixels;
  if (projection == Projection::perspective) view_height = view_height * distance;
  return {centre, distance, view_height};
}
}  // namespace

Camera Camera::framing(const Box& box, fx yaw_deg, fx pitch_deg, int width, int height, Projection projection) {
  const Framing f = frame_box(box, yaw_deg, pitch_deg, width, height, projection);
  return orbit(f.target, f.distance, yaw_deg, pitch_deg, f.view_height, width, height, projection);
}

Camera Camera::framing(const Field& field, fx yaw_deg, fx pitch_deg, int width, int height, Projection projection) {
  const Box box = field.bounds();
  const Framing f = frame_box(box, yaw_deg, pitch_deg, width, height, projection);
  const Camera cam = orbit(f.target, f.distance, yaw_deg, pitch_deg, f.view_height, width, height, projection);
  // The probe only needs the silhouette to a fraction of its own spacing.
  const fx spacing_x = fx::from_int(cam.width()) / framing_probe;
  const fx spacing_y = fx::from_int(cam.height()) / framing_probe;
  const fx step = cam.pixel_size_at(f.distance);
  fx x0 = fx::max(), y0 = fx::max(), x1 = fx::min(), y1 = fx::min();
  for (int gy = 0; gy < framing_probe; ++gy) {
    for (int gx = 0; gx < framing_probe; ++gx) {
      const fx px = spacing_x * gx + spacing_x / 2, py = spacing_y * gy + spacing_y / 2;
      const Ray r = cam.ray(px, py);
      fx t_near, t_far;
      if (!ray_box(r, box, t_near, t_far)) continue;
      if (!march(field, r, t_near, t_far, step, step).hit) continue;
      x0 = fmin(x0, px); x1 = fmax(x1, px);
      y0 = fmin(y0, py); y1 = fmax(y1, py);
    }
  }
  if (x1 < x0) return cam;
  // The silhouette lies between the outermost hit and the next probe: count half a spacing.
  x0 -= spacing_x / 2; x1 += spacing_x / 2;
  y0 -= spacing_y / 2; y1 += spacing_y / 2;
  const fx half_extent = fmax(fmax(x1 - x0, y1 - y0) / 2, fx::from_int(1));
  const int shorter = cam.width() < cam.height() ? cam.width() : cam.height();
  const fx scale = fx::from_int(shorter) * fx::ratio(85, 200) / half_extent;
  // Move the target so the silhouette's centre comes to the image centre (at the target's
  // depth, where a pixel is pixel_size_at(distance) wide).
  const fx du = (x0 + x1) / 2 - fx::from_int(cam.width()) / 2;
  const fx dv = fx::from_int(cam.height()) / 2 - (y0 + y1) / 2;
  const vec3 target = f.target + (cam.right() * du + cam.up() * dv) * step;
  return orbit(target, f.distance, yaw_deg, pitch_deg, f.view_height / scale, width, height, projection);
}

Ray Camera::ray(fx px, fx py) const {
  const fx u = px - raw(width_ << (fx::frac_bits - 1));
  const fx v = raw(height_ << (fx::frac_bits - 1)) - py;
  if (projection_ == Projection::orthographic) {
    auto offset = [&](fx r, fx w) {
      return raw(int32_t(round_div(int64_t(r.raw) * u.raw + int64_t(w.raw) * v.raw, focal_.raw)));
    };
    const vec3 origin{eye_.x + offset(right_.x, up_.x), eye_.y + offset(right_.y, up_.y),
                      eye_.z + offset(right_.z, up_.z)};
    return {origin, forward_};
  }
  // forward * focal + right * u + up * v, all in Q32 pixel units.
  auto comp = [&](fx f, fx r, fx w) {
    return int64_t(f.raw) * focal_.raw + int64_t(r.raw) * u.raw + int64_t(w.raw) * v.raw;
  };
  return {eye_, normalize_wide(comp(forward_.x, right_.x, up_.x), comp(forward_.y, right_.y, up_.y),
                               comp(forward_.z, right_.z, up_.z))};
}

Projected Camera::project(const vec3& p) const {
  const vec3 d = p - eye_;
  Projected out;
  out.depth = dot(d, forward_);
  const fx xc = dot(d, right_), yc = dot(d, up_);
  const int64_t cx = int64_t(width_) << (fx::frac_bits - 1), cy = int64_t(height_) << (fx::frac_bits - 1);
  if (projection_ == Projection::orthographic) {
    out.in_front = out.depth.raw >= 0;
    out.x = fx::saturate(cx + round_div(int64_t(xc.raw) * focal_.raw, fx::one_raw));
    out.y = fx::saturate(cy - round_div(int64_t(yc.raw) * focal_.raw, fx::one_raw));
    return out;
  }
  // Points closer than this to the eye plane have no meaningful pixel position.
  out.in_front = out.depth > fx::ratio(1, 1024);
  if (!out.in_front) return out;
  out.x = fx::saturate(cx + round_div(int64_t(xc.raw) * focal_.raw, out.depth.raw));
  out.y = fx::saturate(cy - round_div(int64_t(yc.raw) * focal_.raw, out.depth.raw));
  return out;
}

}  // namespace furrow
