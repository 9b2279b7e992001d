#include "host/svg.hpp"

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

}  // namespace

std::string skeleton_svg(const Canvas& canvas, const PenStyle& style) {
  std::ostringstream out;
  char color[8];
  std::snprintf(color, sizeof color, "#%06x", style.color & 0xffffffu);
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
