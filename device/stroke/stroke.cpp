#include "device/stroke/stroke.hpp"

namespace furrow {
namespace {

vec3 tangent_part(const vec3& v, const vec3& n) { return v - n * dot(v, n); }

// Between a point and the next (a spacing apart) the normal turns by less than this on a smooth
// surface (cos 30 degrees).
constexpr fx smooth_cos = fx::ratio(866, 1000);

// The tone of one skeleton point on this canvas's view, then the point laid.
void lay_point(BrushPen& pen, Canvas& canvas, const StrokePoint& p) {
  const Brush& b = pen.brush();
  fx pressure = p.pressure;
  Rgba color = 0;
  if (b.tone == ToneMode::width || b.tone == ToneMode::color) {
    const fx dark = pen.darkness(canvas, p.point, p.normal);
    if (b.tone == ToneMode::width) pressure = pressure * BrushPen::tone_weight(dark);
    else color = pen.toned_color(dark);
  }
  if (p.starts) {
    pen.jump(canvas, p.point, p.normal, pressure, true);
    pen.lay(canvas, p.point, p.normal, true, pressure, color);  // a dot: the piece has no length
  } else {
    pen.lay(canvas, p.point, p.normal, p.pen_down, pressure, color);
  }
}

}  // namespace

BrushPen::BrushPen(const Brush& brush, uint32_t seed) : brush_(brush), rng_(0x9e3779b97f4a7c15ull ^ seed) {}

fx BrushPen::noise(fx amplitude) {
  if (amplitude.raw == 0) return fx{};
  rng_ ^= rng_ >> 12;
  rng_ ^= rng_ << 25;
  rng_ ^= rng_ >> 27;
  const uint64_t r = rng_ * 0x2545f4914f6cdd1dull;
  const fx unit = fx::from_raw(int32_t(r >> 47) - 65536);  // [-1, 1)
  return unit * amplitude;
}

fx BrushPen::darkness(const Canvas& canvas, const vec3& point, const vec3& normal) const {
  const Camera& cam = canvas.camera();
  if (brush_.tone_source == ToneSource::light) {
    const Projected pr = cam.project(point);
    const int x = pr.x.to_int_floor(), y = pr.y.to_int_floor();
    if (x >= 0 && y >= 0 && x < canvas.width() && y < canvas.height())
      return fx::ratio(255 - canvas.surface_shade(x, y), 255);
  }
  const vec3 to_eye = cam.projection() == Projection::perspective ? normalize(cam.eye() - point) : -cam.forward();
  return fx::from_int(1) - clamp(dot(normal, to_eye), fx{}, fx::from_int(1));
}

fx BrushPen::tone_weight(fx dark) { return fx::ratio(1, 4) + dark * fx::ratio(3, 4); }

Rgba BrushPen::toned_color(fx dark) const {
  const Rgba c = brush_.style.color;
  const uint32_t alpha = c >> 24;
  const uint32_t scaled = uint32_t((tone_weight(dark) * int32_t(alpha)).to_int_round());
  return (c & 0x00ffffffu) | (scaled > 255 ? 255u : scaled) << 24;
}

void BrushPen::jump(Canvas& canvas, const vec3& point, const vec3& normal, fx pressure, bool restart_dash) {
  canvas.path_to(point, normal, false, pressure);
  last_point_ = point;
  if (!restart_dash) return;
  dash_walked_ = fx{};
  dash_on_ = true;
}

void BrushPen::lay(Canvas& canvas, const vec3& point, const vec3& normal, bool drawn, fx pressure, Rgba color) {
  if (brush_.dash.raw > 0) {
    dash_walked_ += length(point - last_point_);
    const fx limit = dash_on_ ? brush_.dash : (brush_.gap.raw > 0 ? brush_.gap : brush_.dash);
    if (dash_walked_ >= limit) {
      dash_walked_ -= limit;
      dash_on_ = !dash_on_;
    }
  }
  last_point_ = point;
  const Camera& cam = canvas.camera();
  const vec3 to_eye = cam.projection() == Projection::perspective ? cam.eye() - point : -cam.forward();
  const bool facing = dot(normal, to_eye).raw > 0;
  canvas.path_to(point, normal, drawn && dash_on_ && facing, pressure, color);
}

StrokeWalker::StrokeWalker(Canvas& canvas, const StrokeParams& params)
    : canvas_(canvas), params_(params), turtle_(canvas.field(), params.turtle), pen_(Brush{}, 0) {
  if (params_.spacing.raw <= 0) params_.spacing = params_.turtle.max_substep;
  if (params_.spacing.raw <= 0) params_.spacing = fx::ratio(1, 256);
  points_.reserve(size_t(params.max_points > 0 ? params.max_points : 0));
}

void StrokeWalker::begin(const Brush& brush, uint32_t seed, fx spacing) {
  pen_ = BrushPen(brush, seed);
  seed_ = seed;
  spacing_ = spacing.raw > 0 ? spacing : params_.spacing;
  points_.clear();
  active_ = true;
  on_surface_ = false;
  canvas_.path_begin(brush.style);
}

void StrokeWalker::keep(const vec3& point, const vec3& normal, bool drawn, bool starts) {
  StrokePoint p;
  p.point = point;
  p.normal = normal;
  p.pressure = pressure_;
  p.pen_down = drawn;
  p.t_us = t_us_;
  p.starts = starts;
  if (points_.size() < points_.capacity()) points_.push_back(p);
  lay_point(pen_, canvas_, p);
}

void StrokeWalker::moved(const vec3& point, const vec3& normal, bool drawn) { keep(point, normal, drawn); }

// The turtle is put down at the hit (turnTo: its heading is set by the first lineTo).
void StrokeWalker::start_at(const Hit& h, const vec3& normal) {
  const Camera& cam = canvas_.camera();
  vec3 side = tangent_part(cam.right(), normal);
  if (length(side) < fx::ratio(1, 100)) side = tangent_part(cam.up(), normal);
  TurtleState st;
  st.position = h.point;
  st.normal = normal;
  st.heading = normalize(side);
  st.pen_down = true;
  turtle_.set_state(st);
  pressure_ = h.pressure;
  t_us_ = h.t_us;
  since_target_ = fx{};
  keep(h.point, normal, false, true);
}

// lineTo: the point is settled onto the surface by the locator, the turtle turns to it (with
// the brush's heading noise) and walks its distance (with the step noise) in floating steps.
// Across a crease (the normal there turns by more than the turtle calls smooth), or where the
// walk strays from the point by more than a spacing, the turtle is set down on the point: a
// floating step slides along a fold instead of crossing it, and the line must follow the pen.
void StrokeWalker::walk_to(const vec3& target) {
  const Located at = locate(canvas_.field(), target, params_.turtle.locator);
  if (!at.ok) {
    on_surface_ = false;  // the next hit starts anew
    return;
  }
  const TurtleState before = turtle_.state();
  const vec3 to = at.point - before.position;
  const fx dist = length(to);
  if (dist.raw == 0) return;
  turtle_.turn_to(to);
  turtle_.turn(pen_.noise(pen_.brush().heading_noise));
  const fx len = dist + dist * pen_.noise(pen_.brush().step_noise);
  if (dot(before.normal, at.normal) >= smooth_cos) {
    if (len.raw > 0 && !turtle_.forward(len, this)) {
      on_surface_ = false;
      return;
    }
    if (length(turtle_.state().position - at.point) <= spacing_) return;
  }
  TurtleState st = turtle_.state();
  const bool drawn = dot(st.normal, at.normal) >= params_.turtle.lift_cos;
  st.position = at.point;
  st.normal = at.normal;
  turtle_.set_state(st);
  turtle_.turn_to(to);
  keep(at.point, at.normal, drawn);
}

// Points every `spacing` along the hits, pressure and time interpolated, each walked to.
void StrokeWalker::resample_to(const Hit& h) {
  const vec3 from = last_.point;
  const vec3 d = h.point - from;
  const fx len = length(d);
  if (len.raw == 0) return;
  const fx spacing = spacing_;
  fx along = spacing - since_target_;
  while (along <= len && on_surface_) {
    const fx u = along / len;
    pressure_ = lerp(last_.pressure, h.pressure, u);
    t_us_ = last_.t_us + (((h.t_us - last_.t_us) * u.raw) >> fx::frac_bits);
    walk_to(from + d * u);
    along += spacing;
  }
  since_target_ = len - (along - spacing);
}

bool StrokeWalker::jumps(const Hit& a, const Hit& b) const {
  const Camera& cam = canvas_.camera();
  const fx screen = fmax(length(vec3{b.px - a.px, b.py - a.py, fx{}}), fx::from_int(1));
  const fx pixel = cam.pixel_size_at(cam.project(a.point).depth);
  return length(b.point - a.point) > pixel * screen * params_.jump_ratio;
}

void StrokeWalker::to(fx px, fx py, fx pressure, int64_t t_us) {
  if (!active_) return;
  Hit h;
  h.pressure = clamp(pressure, fx{}, fx::from_int(1));
  h.t_us = t_us;
  h.px = px;
  h.py = py;
  vec3 normal;
  if (!canvas_.pick(px, py, h.point, normal)) {
    on_surface_ = false;  // the pen left the object; the stroke resumes where it comes back
    return;
  }
  if (!on_surface_ || jumps(last_, h)) {
    start_at(h, normal);
    on_surface_ = true;
  } else {
    resample_to(h);
  }
  last_ = h;
  canvas_.flush();
}

void StrokeWalker::end() {
  if (!active_) return;
  if (on_surface_ && length(last_.point - turtle_.state().position) > spacing_ / 16) {
    pressure_ = last_.pressure;
    t_us_ = last_.t_us;
    walk_to(last_.point);
  }
  canvas_.flush();
  active_ = false;
  on_surface_ = false;
}

void lay_stroke(Canvas& canvas, const Stroke& stroke) {
  BrushPen pen(stroke.brush, stroke.seed);
  canvas.path_begin(stroke.brush.style);
  for (const StrokePoint& p : stroke.points) lay_point(pen, canvas, p);
}

Rect draw_stroke(Canvas& canvas, const Stroke& stroke) {
  lay_stroke(canvas, stroke);
  return canvas.flush();
}

}  // namespace furrow
