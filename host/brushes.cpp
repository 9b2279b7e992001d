#include "host/brushes.hpp"

#include "host/values.hpp"

namespace furrow::host {

namespace {

// World length of `pixels` at the model's centre in this view.
fx view_pixels(const Field& field, const Camera& camera, int32_t pixels) {
  const fx pixel = camera.pixel_size_at(dot(field.bounds().center() - camera.eye(), camera.forward()));
  return pixel * pixels;
}

}  // namespace

BrushKind parse_brush(std::string_view text, std::string_view what) {
  for (const BrushName& b : brush_names)
    if (b.name == text) return b.kind;
  usage_error(std::string(what) + ": expected one of " + brush_list() + ", got " + single_quoted(text));
}

std::string brush_list() {
  std::string s;
  for (const BrushName& b : brush_names) s += (s.empty() ? "" : ", ") + std::string(b.name);
  return s;
}

fx turtle_step_for_view(const Field& field, const Camera& camera) {
  return fmax(view_pixels(field, camera, 3) / 2, fx::ratio(1, 2048));
}

BrushSetup make_brush(BrushKind kind, const Field& field, const Camera& camera) {
  BrushSetup b{Brush{}, turtle_step_for_view(field, camera)};
  switch (kind) {
    case BrushKind::plain: break;
    case BrushKind::engraved:
      // Each walk to the next point is a few sub-steps long, so the noise bends it visibly; the
      // next point pulls the line back to the pen.
      b.brush.heading_noise = degrees_to_radians(fx::from_int(9));
      b.brush.step_noise = fx::ratio(1, 4);
      b.spacing = view_pixels(field, camera, 8);
      break;
    case BrushKind::dashed:
      b.brush.dash = view_pixels(field, camera, 9);
      b.brush.gap = view_pixels(field, camera, 6);
      break;
    case BrushKind::tone:
      b.brush.tone = ToneMode::width;
      b.brush.style.max_width = fx::from_int(7);
      break;
    case BrushKind::tone_color: b.brush.tone = ToneMode::color; break;
  }
  return b;
}

}  // namespace furrow::host
