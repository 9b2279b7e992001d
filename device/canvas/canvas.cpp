#include "device/canvas/canvas.hpp"

namespace furrow {

void FrameHash::add(const uint32_t* pixels, size_t count) {
  uint64_t h = h_;
  for (size_t i = 0; i < count; ++i) {
    const uint32_t p = pixels[i];
    for (int b = 0; b < 4; ++b) {
      h ^= (p >> (8 * b)) & 0xffu;
      h *= 0x100000001b3ull;
    }
  }
  h_ = h;
}

Canvas::Canvas(const Field& field, const Camera& camera, const CanvasLimits& limits)
    : field_(&field), camera_(camera), limits_(limits),
      band_rows_(limits.band_rows > 0 && limits.band_rows < camera.height() ? limits.band_rows : 0) {
  const int rows = band_rows();
  // The frame is composed from depth, shade and sheen: the normals and a shaded copy of the
  // background would be 10 bytes a pixel more (the edge pass, which needs them, is not run).
  surface_.with_normals = false;
  surface_.with_background = false;
  surface_.resize_rows(camera.width(), camera.height(), 0, rows);
  ink_.resize_rows(camera.width(), camera.height(), 0, rows);
  frame_.assign(size_t(camera.width()) * size_t(rows), 0xff000000u);
  background_row_.assign(size_t(camera.width()), 0);
  skeleton_.reserve(size_t(limits.max_skeleton_points));
  if (banded()) steps_.reserve(size_t(limits.max_ink_steps > 0 ? limits.max_ink_steps : 0));
}

void Canvas::render_background_rows(int row_begin, int row_end, RenderStats* stats) {
  render_rows(*field_, camera_, surface_, row_begin, row_end, stats);
}

void Canvas::finish_background() {
  compose(Rect{0, 0, width(), height()});
  dirty_.add_all(width(), height());
}

void Canvas::compose_rows(int row_begin, int row_end) { compose(Rect{0, row_begin, width(), row_end}); }

void Canvas::compose(const Rect& r) {
  const Rect c = rect_intersection(r, Rect{0, surface_.row0, width(), surface_.row0 + surface_.rows});
  for (int y = c.y0; y < c.y1; ++y) {
    surface_.background_row(y, c.x0, c.x1, background_row_.data());
    composite_row(background_row_.data(), ink_, frame_.data() + ink_.index(0, y), y, c.x0, c.x1);
  }
}

void Canvas::hold_row(int y, RenderStats* stats) const {
  if (surface_rendered_ && surface_.holds(y)) return;
  // Bands sit on multiples of band_rows(); the last one is moved up to stay whole.
  const int first = (y / band_rows_) * band_rows_;
  surface_.resize_rows(width(), height(), first, band_rows_);
  render_rows(*field_, camera_, surface_, surface_.row0, surface_.row0 + surface_.rows, stats);
  surface_rendered_ = true;
  ++bands_rendered_;
}

fx Canvas::surface_depth(int x, int y) const {
  if (banded()) hold_row(y);
  return surface_.depth_at(x, y);
}

uint8_t Canvas::surface_shade(int x, int y) const {
  if (banded()) hold_row(y);
  return surface_.shade[surface_.index(x, y)];
}

Rect Canvas::object_box() const {
  if (object_box_known_) return object_box_;
  Rect box{width(), height(), 0, 0};
  for (int y = 0; y < height(); ++y) {
    if (banded()) hold_row(y);
    const int32_t* row = surface_.depth.data() + surface_.index(0, y);
    for (int x = 0; x < width(); ++x) {
      if (row[x] == depth_none) continue;
      if (x < box.x0) box.x0 = x;
      if (x >= box.x1) box.x1 = x + 1;
      if (y < box.y0) box.y0 = y;
      if (y >= box.y1) box.y1 = y + 1;
    }
  }
  if (box.empty()) box = Rect{};
  // A whole-frame canvas may render its background again, so only a banded one keeps it.
  object_box_known_ = banded();
  object_box_ = box;
  return box;
}

Rect Canvas::render_band(int band, RenderStats* stats) {
  if (!banded() || band < 0 || band >= band_count()) return {};
  const Rect rows{0, band * band_rows_, width(), imin(height(), (band + 1) * band_rows_)};
  hold_row(rows.y0, stats);
  // The ink window must be the background's (the last band is moved up to stay whole).
  ink_.resize_rows(width(), height(), surface_.row0, surface_.rows);
  pen_ = InkVertex{};
  for (const InkStep& step : steps_) apply(step);
  compose(rows);
  return rows;
}

void Canvas::clear_ink() {
  ink_.clear();
  skeleton_.clear();
  steps_.clear();
  steps_dropped_ = 0;
  pen_ = InkVertex{};
  if (!banded()) finish_background();
}

void Canvas::clear_ink(const Rect& r) {
  const Rect c = rect_intersection(r, Rect{0, 0, width(), height()});
  if (banded() || c.empty()) return;
  ink_.clear_rect(c);
  pending_ = pending_.empty() ? c : rect_union(pending_, c);
}

void Canvas::record(InkOp op, const InkVertex& at) {
  const InkStep step{at, op};
  if (!banded()) {
    const Rect touched = apply(step);
    pending_ = pending_.empty() ? touched : (touched.empty() ? pending_ : rect_union(pending_, touched));
  } else if (steps_.size() < steps_.capacity()) {
    steps_.push_back(step);
  } else {
    ++steps_dropped_;
  }
}

Rect Canvas::apply(const InkStep& step) {
  const InkVertex a = pen_, &b = step.at;
  if (step.op != InkOp::begin_stroke) pen_ = b;
  switch (step.op) {
    case InkOp::begin_stroke: ink_.begin_stroke(); return {};
    case InkOp::move: return {};
    case InkOp::erase: return ink_.erase_segment(a, b);
    case InkOp::draw: break;
  }
  // The surface under a wide stroke slopes away from the skeleton point; allow the depth a
  // few stroke widths of slope before calling a pixel hidden.
  const fx pixel = camera_.pixel_size_at(fmin(a.depth, b.depth));
  const fx tolerance = pixel * (fmax(a.width, b.width) * 2 + fx::from_int(4));
  return ink_.draw_segment(a, b, surface_.depth.data(), tolerance);
}

void Canvas::set_camera(const Camera& camera) {
  if (camera.width() != width() || camera.height() != height()) return;
  camera_ = camera;
  ink_.clear();
  skeleton_.clear();
  in_stroke_ = false;
  have_last_ = false;
}

void Canvas::set_scene(const Field& field, const Camera& camera) {
  if (camera.width() != width() || camera.height() != height()) return;
  field_ = &field;
  set_camera(camera);
}

void Canvas::stroke_begin(const PenStyle& style) {
  style_ = style;
  in_stroke_ = true;
  have_last_ = false;
  record(InkOp::begin_stroke, {});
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
  const fx depth = surface_depth(ix, iy);
  if (depth.raw == depth_none) return false;
  const Ray ray = camera_.ray(px, py);
  const fx along = dot(ray.dir, camera_.forward());
  if (along.raw <= 0) return false;
  fx t_near, t_far;
  if (!ray_box(ray, field_->bounds(), t_near, t_far)) return false;
  const fx pixel = camera_.pixel_size_at(depth);
  const fx t_guess = depth / along;
  const fx t_start = fmax(t_near, t_guess - pixel * 4);
  const Hit hit = march(*field_, ray, t_start, t_far, pixel / 4, fx::from_raw(16));
  if (!hit.hit) return false;
  out.on_surface = true;
  out.point = hit.point;
  out.normal = normalize(field_->gradient(hit.point));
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

void Canvas::emit(const Sample& s, bool pen_down) {
  if (skeleton_.size() < skeleton_.capacity()) skeleton_.push_back({s.point, s.normal, s.pressure, pen_down});
  record(!pen_down ? InkOp::move : (style_.eraser ? InkOp::erase : InkOp::draw), vertex(s));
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
  const Located m = locate(*field_, mid);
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
    // A dot, so a tap leaves a mark and the stroke has a round start.
    record(style_.eraser ? InkOp::erase : InkOp::draw, vertex(s));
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
  record(InkOp::begin_stroke, {});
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
    compose(r);
    dirty_.add(r);
  }
  return r;
}

}  // namespace furrow
