#include "host/svg.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace furrow::host {

namespace {

// Only what the picture shows: a point the surface in front of it does not hide.
bool visible(const Canvas& canvas, const Projected& p) {
  const SurfaceBuffers& s = canvas.surface();
  const int x = p.x.to_int_floor(), y = p.y.to_int_floor();
  if (!p.in_front || x < 0 || y < 0 || x >= s.width || y >= s.height) return false;
  const int32_t d = s.depth[size_t(y) * s.width + x];
  if (d == depth_none) return false;
  const fx tolerance = canvas.camera().pixel_size_at(p.depth) * 8;
  return p.depth <= fx::from_raw(d) + tolerance;
}

std::string color_text(uint32_t color) {
  char text[8];
  std::snprintf(text, sizeof text, "#%06x", color & 0xffffffu);
  return text;
}

// One stroke's visible pieces, each a path of two points or more, appended to `out`.
void stroke_paths(const Canvas& canvas, const Stroke& stroke, double mm_per_px, std::string& out) {
  char number[64];
  std::string path;
  int points = 0;
  double pressure = 0;
  const auto end_path = [&] {
    if (points > 1) {
      const PenStyle& st = stroke.brush.style;
      const double width = double(st.min_width) + (double(st.max_width) - double(st.min_width)) * pressure / points;
      std::snprintf(number, sizeof number, "\" stroke-width=\"%.3f\"/>\n", width * mm_per_px);
      out += path;
      out += number;
    }
    path.clear();
    points = 0;
    pressure = 0;
  };
  for (const StrokePoint& sp : stroke.points) {
    const Projected p = canvas.camera().project(sp.point);
    const bool seen = visible(canvas, p);
    if (!(sp.pen_down && seen && points > 0)) end_path();
    if (!seen) continue;
    std::snprintf(number, sizeof number, "%s%.3f %.3f", points == 0 ? "<path d=\"M" : " L", double(p.x) * mm_per_px,
                  double(p.y) * mm_per_px);
    path += number;
    pressure += double(sp.pressure);
    ++points;
  }
  end_path();
}

}  // namespace

// Written straight into one string reserved for the most a point can take (untouched pages of
// a large allocation cost no memory): no copy per colour, no regrowth, so a full drawing's SVG
// at an idle reset costs its own size once.
std::string strokes_svg(const Canvas& canvas, const std::vector<const Stroke*>& strokes, double dpi) {
  const double mm_per_px = 25.4 / dpi;
  std::vector<uint32_t> colors;  // in the order first drawn
  size_t points = 0;
  for (const Stroke* s : strokes) {
    if (s->brush.style.eraser) continue;
    const uint32_t c = s->brush.style.color & 0xffffffu;
    if (std::find(colors.begin(), colors.end(), c) == colors.end()) colors.push_back(c);
    points += s->points.size();
  }
  char size[160];
  std::snprintf(size, sizeof size, "width=\"%.3fmm\" height=\"%.3fmm\" viewBox=\"0 0 %.3f %.3f\"",
                canvas.width() * mm_per_px, canvas.height() * mm_per_px, canvas.width() * mm_per_px,
                canvas.height() * mm_per_px);
  std::string out;
  out.reserve(1024 + colors.size() * 128 + strokes.size() * 64 + points * 48);
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" ";
  out += size;
  out += ">\n";
  for (uint32_t c : colors) {
    out += "<g fill=\"none\" stroke=\"" + color_text(c) + "\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n";
    for (const Stroke* s : strokes)
      if (!s->brush.style.eraser && (s->brush.style.color & 0xffffffu) == c) stroke_paths(canvas, *s, mm_per_px, out);
    out += "</g>\n";
  }
  out += "</svg>\n";
  return out;
}

std::string skeleton_svg(const Canvas& canvas, const PenStyle& style) {
  std::ostringstream out;
  const std::string color = color_text(style.color);
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << canvas.width() << "\" height=\"" << canvas.height()
      << "\" viewBox=\"0 0 " << canvas.width() << " " << canvas.height() << "\">\n"
      << "<g fill=\"none\" stroke=\"" << color << "\" stroke-linecap=\"round\" stroke-linejoin=\"round\" stroke-width=\""
      << (double(style.min_width) + double(style.max_width)) / 2 << "\">\n";
  // A lifted pen or a hidden point ends the path; a visible point starts the next one. A path
  // of one point (the pen lifted, then lifted again) draws nothing and is left out.
  std::ostringstream path;
  int points = 0;
  const auto end_path = [&] {
    if (points > 1) out << path.str() << "\"/>\n";
    path.str("");
    points = 0;
  };
  for (const SkeletonPoint& sp : canvas.skeleton()) {
    const Projected p = canvas.camera().project(sp.point);
    const bool seen = visible(canvas, p);
    if (sp.pen_down && seen && points > 0) {
      path << " L" << double(p.x) << " " << double(p.y);
      ++points;
      continue;
    }
    end_path();
    if (seen) {
      path << "<path d=\"M" << double(p.x) << " " << double(p.y);
      points = 1;
    }
  }
  end_path();
  out << "</g>\n</svg>\n";
  return out.str();
}

}  // namespace furrow::host
