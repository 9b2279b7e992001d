// What the kiosk's overlays are drawn with (the tool strip's icons, the idle hint's letters):
// lines as distances from a pixel's centre, antialiased by covering half a pixel either side.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "device/ink/ink.hpp"

namespace furrow::host {

struct P {
  double x, y;
};

inline double segment_distance(P p, P a, P b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  const double t = len2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(p.x - a.x - t * dx, p.y - a.y - t * dy);
}

inline double polyline_distance(P p, const std::vector<P>& line) {
  double d = 1e9;
  for (size_t i = 1; i < line.size(); ++i) d = std::min(d, segment_distance(p, line[i - 1], line[i]));
  if (line.size() == 1) d = std::hypot(p.x - line[0].x, p.y - line[0].y);  // a dot
  return d;
}

// `over` laid on `under` with coverage `a` (clamped to 0..1) times its own alpha; opaque result.
inline Rgba mix(Rgba under, Rgba over, double a) {
  a = std::clamp(a, 0.0, 1.0) * double((over >> 24) & 0xff) / 255.0;
  Rgba out = 0xff000000;
  for (int s = 0; s < 24; s += 8) {
    const double u = double((under >> s) & 0xff), o = double((over >> s) & 0xff);
    out |= Rgba(std::lround(u + (o - u) * a)) << s;
  }
  return out;
}

}  // namespace furrow::host
