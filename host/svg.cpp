#include "host/svg.hpp"

#include <cstdio>
#include <sstream>

#include "files/files.hpp"
#include "host/commands.hpp"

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
  bool open = false;
  for (const SkeletonPoint& sp : canvas.skeleton()) {
    const Projected p = canvas.camera().project(sp.point);
    const bool seen = visible(canvas, p);
    if (sp.pen_down && seen && open) {
      out << " L" << double(p.x) << " " << double(p.y);
      continue;
    }
    // A lifted pen or a hidden point ends the path; a visible point starts the next one.
    if (open && !(sp.pen_down && seen)) out << "\"/>\n";
    open = seen;
    if (seen) out << "<path d=\"M" << double(p.x) << " " << double(p.y);
  }
  if (open) out << "\"/>\n";
  out << "</g>\n</svg>\n";
  return out.str();
}

void write_skeleton_svg(const std::string& path, const Canvas& canvas, const PenStyle& style) {
  std::string error;
  if (!files::write_file_atomically(path, skeleton_svg(canvas, style), error)) throw CommandError(error);
}

}  // namespace furrow::host
