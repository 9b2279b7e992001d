#include "device/canvas/canvas.hpp"

namespace furrow {

Canvas::Canvas(const Field& field, const Camera& camera, const CanvasLimits& limits)
    : field_(field), camera_(camera), limits_(limits) {
  surface_.resize(camera.width(), camera.height());
  ink_.resize(camera.width(), camera.height());
  frame_.assign(size_t(camera.width()) * size_t(camera.height()), 0xff000000u);
  skeleton_.reserve(size_t(limits.max_skeleton_points));
}

void Canvas::render_background_rows(int row_begin, int row_end, RenderStats* stats) {
  render_rows(field_, camera_, surface_, row_begin, row_end, stats);
}

void Canvas::finish_background() {
  const Rect all{0, 0, width(), height()};
  composite(surface_.background.data(), ink_, frame_.data(), all);
  dirty_.add_all(width(), height());
}

void Canvas::clear_ink() {
  ink_.clear();
  skeleton_.clear();
  finish_background();
}

void Canvas::stroke_begin(const PenStyle& style) {
  style_ = style;
  in_stroke_ = true;
  have_last_ = false;
  ink_.begin_stroke();
}

void Canvas::stroke_end() {
  in_stroke_ = false;
  have_last_ = false;
}

bool Canvas::cast(fx px, fx py, Sample& out) const {
  const int ix = px.to_int_floor(), iy = py.to_int_floor();
  if (ix < 0 || iy < 0 || ix >= width() || iy >= height()) return false;
  // The background already knows whether this pixel shows the object and how deep; a pen
  // sample off the object is a miss without marching.
  const fx depth = surface_.depth_at(ix, iy);
  if (depth.raw == depth_none) return false;
  const Ray ray = camera_.ray(px, py);
  const fx along = dot(ray.dir, camera_.forward());
  if (along.raw <= 0) return false;
  fx t_near, t_far;
  if (!ray_box(ray, field_.bounds(), t_near, t_far)) return false;
  const fx pixel = camera_.pixel_size_at(depth);
  const fx t_guess = depth / along;
  const fx t_start = fmax(t_near, t_guess - pixel * 4);
  const Hit hit = march(field_, ray, t_start, t_far, pixel / 4, fx::from_raw(16));
  if (!hit.hit) return false;
  out.on_surface = true;
  out.point = hit.point;
  out.normal = normalize(field_.gradient(hit.point));
  out.screen = camera_.project(hit.point);
  return out.screen.in_front;
}

bool Canvas::pick(fx px, fx py, vec3& point, vec3& normal) const {
  Sample s;
  if (!cast(px, py, s)) return false;
  point = s.point;
  normal = s.normal;
  return true;
}

InkVertex Canvas::vertex(const Sample& s) const {
  return {s.screen.x, s.screen.y, s.screen.depth, lerp(style_.min_width, style_.max_width, s.pressure),
          s.color != 0 ? s.color : style_.color};
}

void Canvas::draw_piece(const Sample& a, const Sample& b) {
  const InkVertex va = vertex(a), vb = vertex(b);
  Rect touched;
  if (style_.eraser) {
    touched = ink_.erase_segment(va, vb);
  } else {
    // The surface under a wide stroke slopes away from the skeleton point; allow the depth a
    // few stroke widths of slope before calling a pixel hidden.
    const fx pixel = camera_.pixel_size_at(fmin(va.depth, vb.depth));
    const fx tolerance = pixel * (fmax(va.width, vb.width) * 2 + fx::from_int(4));
    touched = ink_.draw_segment(va, vb, surface_.depth.data(), tolerance);
  }
  pending_ = pending_.empty() ? touched : (touched.empty() ? pending_ : rect_union(pending_, touched));
}

void Canvas::emit(const Sample& s, bool pen_down) {
  if (skeleton_.size() < skeleton_.capacity()) skeleton_.push_back({s.point, s.normal, s.pressure, pen_down});
  if (pen_down) draw_piece(last_drawn_, s);
  last_drawn_ = s;
}

void Canvas::join(const Sample& a, const Sample& b, int depth) {
  const fx dx = b.screen.x - a.screen.x, dy = b.screen.y - a.screen.y;
  const fx screen_len = length(vec3{dx, dy, fx{}});
  const bool short_enough = screen_len <= fx::from_int(limits_.join_max_pixels);
  if (short_enough || depth >= limits_.join_max_depth) {
    // A piece that is still long on screen after all the halving jumps between parts of the
    // surface (over a fold or a silhouette): lift the pen rather than draw across the gap.
    const bool jump = !short_enough && screen_len > fx::from_int(limits_.join_max_pixels * 2);
    const bool fold = dot(a.normal, b.normal) < limits_.lift_cos;
    emit(b, !jump && !fold);
    return;
  }
  const vec3 mid = (a.point + b.point) * fx::ratio(1, 2);
  const Located m = locate(field_, mid);
  Sample ms;
  if (m.ok) {
    ms.on_surface = true;
    ms.point = m.point;
    ms.normal = m.normal;
    ms.pressure = (a.pressure + b.pressure) * fx::ratio(1, 2);
    ms.screen = camera_.project(m.point);
  }
  if (!m.ok || !ms.screen.in_front) {
    emit(b, false);
    return;
  }
  join(a, ms, depth + 1);
  join(ms, b, depth + 1);
}

void Canvas::stroke_to(fx px, fx py, fx pressure) {
  if (!in_stroke_) return;
  Sample s;
  if (!cast(px, py, s)) {
    have_last_ = false;  // the pen left the object; the stroke resumes where it comes back
    return;
  }
  s.pressure = clamp(pressure, fx{}, fx::from_int(1));
  if (!have_last_) {
    emit(s, false);
    draw_piece(s, s);  // a dot, so a tap leaves a mark and the stroke has a round start
  } else {
    join(last_, s, 0);
  }
  last_ = s;
  have_last_ = true;
  flush();
}

void Canvas::path_begin(const PenStyle& style) {
  style_ = style;
  have_last_ = false;
  ink_.begin_stroke();
}

void Canvas::path_to(const vec3& point, const vec3& normal, bool drawn, fx pressure, Rgba color) {
  Sample s;
  s.color = color;
  s.on_surface = true;
  s.point = point;
  s.normal = normal;
  s.pressure = clamp(pressure, fx{}, fx::from_int(1));
  s.screen = camera_.project(point);
  if (!s.screen.in_front) {
    have_last_ = false;
    return;
  }
  emit(s, drawn && have_last_);
  have_last_ = true;
}

Rect Canvas::flush() {
  const Rect r = rect_intersection(pending_, Rect{0, 0, width(), height()});
  pending_ = Rect{};
  if (!r.empty()) {
    composite(surface_.background.data(), ink_, frame_.data(), r);
    dirty_.add(r);
  }
  return r;
}

}  // namespace furrow
