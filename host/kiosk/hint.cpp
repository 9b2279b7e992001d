#include "host/kiosk/hint.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "host/kiosk/line_art.hpp"

namespace furrow::host {

namespace {

// The strip's colours: its buttons' face and edge, its graphite.
constexpr Rgba card_face = 0xfffbfaf7, card_edge = 0xffdcd6cb, letters = 0xff3a3f4b, shadow = 0x40302a20;

// Glyphs in units of the x-height, y up from the baseline: lines and the advance to the next.
struct Glyph {
  char c;
  double advance;
  std::vector<std::vector<P>> lines;
};

std::vector<P> arc(double cx, double cy, double rx, double ry, double from_deg, double to_deg) {
  std::vector<P> out;
  const int n = std::max(4, int(std::fabs(to_deg - from_deg) / 12));
  for (int i = 0; i <= n; ++i) {
    const double a = (from_deg + (to_deg - from_deg) * i / n) * std::numbers::pi / 180;
    out.push_back({cx + rx * std::cos(a), cy + ry * std::sin(a)});
  }
  return out;
}

std::vector<P> joined(std::vector<P> a, const std::vector<P>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The bowl of a, d, o, p: an ellipse filling the x-height.
std::vector<P> bowl() { return arc(0.42, 0.5, 0.42, 0.5, 0, 360); }
// The shoulder of h, n and r, from the stem.
std::vector<P> shoulder(double to_deg, double width) {
  return arc(width / 2, 0.55, width / 2, 0.45, 180, to_deg);
}

const std::vector<Glyph>& font() {
  static const std::vector<Glyph> glyphs = {
      {' ', 0.45, {}},
      {'U', 1.1, {joined(joined({{0, 1.5}}, arc(0.46, 0.46, 0.46, 0.46, 180, 360)), {{0.92, 1.5}})}},
      {'P', 0.95, {{{0, 0}, {0, 1.5}}, joined(joined({{0, 1.5}, {0.4, 1.5}}, arc(0.4, 1.12, 0.38, 0.38, 90, -90)), {{0, 0.74}})}},
      {'a', 1.0, {bowl(), {{0.84, 1}, {0.84, 0}}}},
      {'c', 0.85, {arc(0.42, 0.5, 0.42, 0.5, 45, 315)}},
      {'d', 1.0, {bowl(), {{0.84, 1.5}, {0.84, 0}}}},
      {'e', 0.92, {joined({{0.02, 0.5}, {0.84, 0.5}}, arc(0.42, 0.5, 0.42, 0.5, 0, 320))}},
      {'h', 0.98, {{{0, 0}, {0, 1.5}}, joined(shoulder(0, 0.76), {{0.76, 0}})}},
      {'i', 0.36, {{{0, 0}, {0, 1}}, {{0, 1.34}}}},
      {'l', 0.36, {{{0, 0}, {0, 1.5}}}},
      {'k', 0.86, {{{0, 0}, {0, 1.5}}, {{0.72, 1}, {0, 0.38}}, {{0.24, 0.58}, {0.76, 0}}}},
      {'n', 0.98, {{{0, 0}, {0, 1}}, joined(shoulder(0, 0.76), {{0.76, 0}})}},
      {'o', 0.98, {bowl()}},
      {'p', 1.0, {bowl(), {{0, 1}, {0, -0.5}}}},
      {'r', 0.68, {{{0, 0}, {0, 1}}, shoulder(60, 0.8)}},
      {'t', 0.66, {joined({{0.18, 1.32}, {0.18, 0.22}}, arc(0.44, 0.22, 0.26, 0.22, 180, 290)), {{0, 1}, {0.56, 1}}}},
      {'u', 0.98, {joined({{0, 1}}, arc(0.38, 0.45, 0.38, 0.45, 180, 360)), {{0.76, 1}, {0.76, 0}}}},
      {'w', 1.24, {{{0, 1}, {0.25, 0}, {0.52, 0.8}, {0.79, 0}, {1.04, 1}}}},
  };
  return glyphs;
}

const Glyph* glyph(char c) {
  for (const Glyph& g : font())
    if (g.c == c) return &g;
  return nullptr;
}

constexpr double letter_gap = 0.2, stem = 0.13;  // between letters; line width (x-heights)

double text_width(std::string_view text) {
  double w = 0;
  for (char c : text)
    if (const Glyph* g = glyph(c)) w += g->advance + letter_gap;
  return w - letter_gap;
}

// A glyph placed at `x` along the line.
struct Placed {
  const Glyph* glyph;
  double x;
};

// Distance (x-heights) from the nearest letter at unit point p.
double text_distance(P p, const std::vector<Placed>& placed) {
  double d = 1e9;
  for (const Placed& g : placed) {
    if (p.x < g.x - 0.5 || p.x > g.x + g.glyph->advance + 0.5) continue;
    const P local{p.x - g.x, p.y};
    for (const auto& line : g.glyph->lines) d = std::min(d, polyline_distance(local, line));
  }
  return d;
}

// A pill: signed distance (pixels) from the edge of a rounded box with round ends of radius r.
double pill(double x, double y, double half_w, double r) {
  const double qx = std::max(std::fabs(x) - (half_w - r), 0.0);
  return std::hypot(qx, y) - r;
}

}  // namespace

bool hint_font_has(std::string_view text) {
  return std::all_of(text.begin(), text.end(), [](char c) { return glyph(c) != nullptr; });
}

// The card is a twentieth of the frame's smaller side high (at least 40 pixels), its shadow a
// few pixels more, a little above the bottom edge, centred in what the strip leaves.
Rect hint_place(Size frame, const Rect& avoid, std::string_view text) {
  Rect free{0, 0, frame.width, frame.height};
  if (!avoid.empty()) {
    if (avoid.x0 <= 0 && avoid.x1 < frame.width && avoid.y1 - avoid.y0 >= frame.height) free.x0 = avoid.x1;
    else if (avoid.x1 >= frame.width && avoid.x0 > 0 && avoid.y1 - avoid.y0 >= frame.height) free.x1 = avoid.x0;
    else if (avoid.y1 >= frame.height && avoid.y0 > 0) free.y1 = avoid.y0;
    else if (avoid.y0 <= 0) free.y0 = avoid.y1;
  }
  const int h = std::max(40, std::min(frame.width, frame.height) / 20);
  const double x_height = h * 0.3;
  const int w = std::min(free.x1 - free.x0, int(std::ceil(text_width(text) * x_height + h * 1.4)));
  const int total_h = h + h / 10;
  const int x0 = (free.x0 + free.x1 - w) / 2, y0 = free.y1 - total_h - (free.y1 - free.y0) / 28;
  if (w < h * 2 || y0 < free.y0) return Rect{};  // no room: no card
  return Rect{x0, y0, x0 + w, y0 + total_h};
}

void paint_hint(const Rect& where, const uint32_t* under, int frame_width, std::vector<uint32_t>& out,
                std::string_view text) {
  const int w = where.x1 - where.x0, total_h = where.y1 - where.y0;
  const int h = total_h * 10 / 11;  // the card; the rest is its shadow
  const double s = h * 0.3, r = h / 2.0, drop = std::max(1.5, h / 24.0);
  std::vector<Placed> placed;
  double x = -text_width(text) / 2;
  for (char c : text) {
    const Glyph* g = glyph(c);
    placed.push_back({g, x});
    x += g->advance + letter_gap;
  }
  out.resize(size_t(w) * size_t(total_h));
  for (int y = 0; y < total_h; ++y)
    for (int xx = 0; xx < w; ++xx) {
      const double dx = xx + 0.5 - w / 2.0, dy = y + 0.5 - h / 2.0;
      const double edge = pill(dx, dy, w / 2.0 - 1, r - 1);
      Rgba px = under[size_t(where.y0 + y) * size_t(frame_width) + size_t(where.x0 + xx)];
      px = mix(px, shadow, std::clamp((drop * 2 - pill(dx, dy - drop, w / 2.0 - 1, r - 1)) / (drop * 3), 0.0, 1.0));
      px = mix(px, card_edge, 0.5 - edge);
      px = mix(px, card_face, -0.5 - edge);
      // Letters: baseline a little under the middle, caps and ascenders reach up by half again.
      const P u{dx / s, (h * 0.5 + s * 0.5 - (y + 0.5)) / s};
      px = mix(px, letters, 0.5 - (text_distance(u, placed) - stem / 2) * s);
      out[size_t(y) * size_t(w) + size_t(xx)] = px;
    }
}

}  // namespace furrow::host
