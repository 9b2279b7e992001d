#include "host/kiosk/tool_strip.hpp"

#include <algorithm>
#include <cmath>

#include "host/commands.hpp"
#include "host/kiosk/line_art.hpp"

namespace furrow::host {

namespace {

constexpr Rgba strip_paper = 0xfff3f0ea, strip_edge = 0xffd6d0c4, face = 0xfffbfaf7, face_edge = 0xffdcd6cb;
constexpr Rgba graphite = 0xff3a3f4b, muted = 0xffb9b4aa, alarm_face = 0xffefd3c8, alarm_ink = 0xff9a3b22;

// Each motif's stamp shows a first step of its curve, in the icon's unit square.
std::vector<P> motif_glyph(int motif) {
  switch (motif) {
    case 0: return {{-.7, .5}, {-.7, -.5}, {.1, -.5}, {.1, .2}, {-.3, .2}, {-.3, -.1}, {.5, -.1}, {.5, .5}, {.7, .5}};  // meander
    case 1: return {{-.7, .3}, {-.35, -.3}, {0, .3}, {.35, -.3}, {.7, .3}};                                       // dragon
    case 2: return {{-.6, -.6}, {-.6, .6}, {-.2, .6}, {-.2, 0}, {.2, 0}, {.2, .6}, {.6, .6}, {.6, -.6}};          // hilbert
    case 3: return {{-.35, -.6}, {.35, -.6}, {.7, 0}, {.35, .6}, {-.35, .6}, {-.7, 0}, {-.35, -.6}};             // gosper
    case 4: return {{-.7, .55}, {0, -.65}, {.7, .55}, {-.7, .55}, {-.35, -.05}, {.35, -.05}, {0, .55}};          // sierpinski
    default: return {{-.75, .3}, {-.25, .3}, {0, -.3}, {.25, .3}, {.75, .3}};                                     // koch
  }
}

// Ink coverage of an icon at unit position p (-1..1 across the button), and its colour there.
struct Icon {
  Rgba color = graphite;
  double stroke = 0.11;  // line thickness, units
  std::vector<std::vector<P>> lines;
  double disc = 0, ring = 0;  // radii; 0: none
  bool taper = false, fade = false, dashes = false;

  double distance(P p) const {
    double d = 1e9;
    if (disc > 0) d = std::min(d, std::hypot(p.x, p.y) - disc);
    if (ring > 0) d = std::min(d, std::fabs(std::hypot(p.x, p.y) - ring) - stroke / 2);
    for (const auto& line : lines) {
      double t = stroke / 2;
      if (taper) t = 0.02 + 0.14 * (p.x + 1) / 2;
      if (dashes && std::fmod(p.x + 2.0, 0.5) > 0.3) continue;
      d = std::min(d, polyline_distance(p, line) - t);
    }
    return d;
  }
};

// A full drawing: the tools that make room are marked.
bool calls_for_tap(ToolId id, const StripState& st) {
  return st.drawing_full && (id.kind == ToolKind::undo || id.kind == ToolKind::clear);
}

Icon icon_for(const ToolButton& b, const StripSpec& spec, const StripState& st) {
  Icon icon;
  switch (b.id.kind) {
    case ToolKind::color: icon.disc = 0.55; icon.color = spec.palette[size_t(b.id.index)]; break;
    case ToolKind::width: icon.disc = 0.14 + 0.17 * b.id.index; icon.color = spec.palette[size_t(st.color)]; break;
    case ToolKind::brush: {
      std::vector<P> line;
      for (int i = 0; i <= 16; ++i) {
        const double x = -0.7 + 1.4 * i / 16;
        line.push_back({x, b.id.index == 1 ? 0.18 * std::sin(x * 9) : 0.0});
      }
      icon.lines = {line};
      icon.dashes = b.id.index == 2;
      icon.taper = b.id.index == 3;
      icon.fade = b.id.index == 4;
      icon.stroke = 0.16;
      break;
    }
    case ToolKind::stamp: icon.lines = {motif_glyph(b.id.index)}; icon.stroke = 0.09; break;
    case ToolKind::eraser: icon.lines = {{{-.6, -.3}, {.6, -.3}, {.6, .3}, {-.6, .3}, {-.6, -.3}}, {{-.15, -.3}, {-.15, .3}}}; break;
    case ToolKind::undo: icon.lines = {{{.6, 0}, {-.6, 0}}, {{-.25, -.35}, {-.6, 0}, {-.25, .35}}}; break;
    case ToolKind::redo: icon.lines = {{{-.6, 0}, {.6, 0}}, {{.25, -.35}, {.6, 0}, {.25, .35}}}; break;
    case ToolKind::clear: icon.lines = {{{-.45, -.45}, {.45, .45}}, {{-.45, .45}, {.45, -.45}}}; break;
    case ToolKind::turn: icon.ring = 0.5; icon.lines = {{{.28, -.62}, {.5, -.1}, {.75, -.5}}}; break;
    case ToolKind::model: icon.ring = 0.6; break;
  }
  const bool disabled = (b.id.kind == ToolKind::undo && !st.can_undo) || (b.id.kind == ToolKind::redo && !st.can_redo);
  if (disabled) icon.color = muted;
  if (b.id.kind == ToolKind::clear && st.clear_armed) icon.color = alarm_ink;
  if (calls_for_tap(b.id, st)) icon.color = alarm_ink;
  return icon;
}

bool selected(ToolId id, const StripState& st) {
  switch (id.kind) {
    case ToolKind::color: return id.index == st.color;
    case ToolKind::width: return id.index == st.width;
    case ToolKind::brush: return id.index == st.brush && !st.eraser && !st.stamp && !st.turn;
    case ToolKind::stamp: return st.stamp == id.index;
    case ToolKind::eraser: return st.eraser;
    case ToolKind::turn: return st.turn;
    case ToolKind::model: return id.index == st.model;
    default: return false;
  }
}

// A rounded square: its signed distance from the edge, in pixels (negative inside).
double rounded_box(double x, double y, double half, double radius) {
  const double qx = std::fabs(x) - half + radius, qy = std::fabs(y) - half + radius;
  return std::hypot(std::max(qx, 0.0), std::max(qy, 0.0)) + std::min(std::max(qx, qy), 0.0) - radius;
}

}  // namespace

std::vector<Rgba> default_palette() { return {0xff2b2f3a, 0xff9a4a2c, 0xff2c4f7c, 0xff4f6b3a, 0xffb8892e}; }

StripSide resolve_side(StripSide asked, bool left_handed, Size screen) {
  if (asked != StripSide::automatic) return asked;
  if (screen.height > screen.width) return StripSide::bottom;
  return left_handed ? StripSide::left : StripSide::right;
}

ToolStrip::ToolStrip(Size screen, const StripSpec& spec) : spec_(spec), side_(resolve_side(spec.side, spec.left_handed, screen)) {
  if (spec_.palette.empty()) spec_.palette = default_palette();
  std::vector<Group> groups;
  if (spec_.models > 1) groups.push_back({ToolKind::model, spec_.models});
  groups.insert(groups.end(), {{ToolKind::color, int(spec_.palette.size())}, {ToolKind::width, spec_.widths},
                               {ToolKind::brush, spec_.brushes}, {ToolKind::stamp, spec_.stamps}, {ToolKind::eraser, 5}});
  layout(screen, groups);
}

// Buttons flow along the edge, group by group with a wider gap between groups, in as few lanes
// as fit: first one lane, shrinking the targets towards min_target_mm, then more lanes.
void ToolStrip::layout(Size screen, const std::vector<Group>& groups_in) {
  const int groups = int(groups_in.size());
  const bool vertical = side_ == StripSide::left || side_ == StripSide::right;
  const int along = vertical ? screen.height : screen.width, across = vertical ? screen.width : screen.height;
  const double px_per_mm = (spec_.dpi > 0 ? spec_.dpi : fallback_dpi) / 25.4;
  const int smallest = int(std::ceil(min_target_mm * px_per_mm));
  int items = 0;
  for (const Group& g : groups_in) items += g.count;
  const auto length = [&](int t) {
    const int gap = std::max(2, t / 6);
    return items * (t + gap) + (groups - 1) * gap * 2 + gap;
  };
  target_ = std::max(smallest, int(std::lround(std::max(spec_.target_mm, min_target_mm) * px_per_mm)));
  while (target_ > smallest && length(target_) > along) --target_;
  gap_ = std::max(2, target_ / 6);
  margin_ = gap_;
  const int lanes = (length(target_) + along - 1) / along;
  const int thickness = lanes * (target_ + gap_) + gap_;
  if (thickness * 3 > across)
    throw CommandError("tool strip: " + std::to_string(items) + " targets of " + std::to_string(int(min_target_mm)) +
                       " mm do not fit a " + std::to_string(screen.width) + "x" + std::to_string(screen.height) + " screen");
  buttons_.clear();
  int pos = margin_, lane = 0;
  const ToolKind actions[] = {ToolKind::eraser, ToolKind::undo, ToolKind::redo, ToolKind::clear, ToolKind::turn};
  for (const Group& g : groups_in) {
    for (int i = 0; i < g.count; ++i) {
      if (pos + target_ > along - margin_) pos = margin_, ++lane;
      const ToolId id = g.kind == ToolKind::eraser ? ToolId{actions[i], 0} : ToolId{g.kind, i};
      const int a0 = pos, c0 = gap_ + lane * (target_ + gap_);
      Rect r = vertical ? Rect{c0, a0, c0 + target_, a0 + target_} : Rect{a0, c0, a0 + target_, c0 + target_};
      buttons_.push_back({id, r});
      pos += target_ + gap_;
    }
    pos += gap_ * 2;
  }
  // The strip's own coordinates became the screen's: lanes count from the edge inwards.
  switch (side_) {
    case StripSide::left: area_ = {0, 0, thickness, screen.height}; break;
    case StripSide::right: area_ = {screen.width - thickness, 0, screen.width, screen.height}; break;
    case StripSide::top: area_ = {0, 0, screen.width, thickness}; break;
    default: area_ = {0, screen.height - thickness, screen.width, screen.height}; break;
  }
  for (ToolButton& b : buttons_) {
    if (side_ == StripSide::right) b.rect = {screen.width - b.rect.x1, b.rect.y0, screen.width - b.rect.x0, b.rect.y1};
    if (side_ == StripSide::bottom) b.rect = {b.rect.x0, screen.height - b.rect.y1, b.rect.x1, screen.height - b.rect.y0};
  }
}

bool ToolStrip::contains(fx x, fx y) const {
  const int px = x.to_int_floor(), py = y.to_int_floor();
  return px >= area_.x0 && px < area_.x1 && py >= area_.y0 && py < area_.y1;
}

// A touch anywhere in a button's share of the strip (half the gap around it) picks it.
std::optional<ToolId> ToolStrip::hit(fx x, fx y) const {
  const int px = x.to_int_floor(), py = y.to_int_floor(), slack = gap_ / 2 + 1;
  for (const ToolButton& b : buttons_)
    if (px >= b.rect.x0 - slack && px < b.rect.x1 + slack && py >= b.rect.y0 - slack && py < b.rect.y1 + slack) return b.id;
  return std::nullopt;
}

const ToolButton* ToolStrip::find(ToolId id) const {
  for (const ToolButton& b : buttons_)
    if (b.id == id) return &b;
  return nullptr;
}

void ToolStrip::set_thumbnail(int model, std::vector<uint32_t> pixels) {
  if (model < 0 || pixels.size() != size_t(target_) * size_t(target_)) return;
  if (thumbnails_.size() <= size_t(model)) thumbnails_.resize(size_t(model) + 1);
  thumbnails_[size_t(model)] = std::move(pixels);
}

void ToolStrip::paint(const StripState& state, std::vector<uint32_t>& out) const {
  const int w = area_.x1 - area_.x0, h = area_.y1 - area_.y0;
  out.assign(size_t(w) * size_t(h), strip_paper);
  // A hairline on the side that faces the object.
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool edge = (side_ == StripSide::left && x == w - 1) || (side_ == StripSide::right && x == 0) ||
                        (side_ == StripSide::top && y == h - 1) || (side_ == StripSide::bottom && y == 0);
      if (edge) out[size_t(y) * size_t(w) + size_t(x)] = strip_edge;
    }
  for (const ToolButton& b : buttons_) {
    const Icon icon = icon_for(b, spec_, state);
    const bool on = selected(b.id, state);
    const double half = target_ / 2.0, cx = (b.rect.x0 + b.rect.x1) / 2.0, cy = (b.rect.y0 + b.rect.y1) / 2.0;
    const double ring = on ? std::max(2.0, target_ / 16.0) : 1.0;
    const Rgba base = (b.id.kind == ToolKind::clear && state.clear_armed) || calls_for_tap(b.id, state) ? alarm_face : face;
    const bool pictured = b.id.kind == ToolKind::model && size_t(b.id.index) < thumbnails_.size() &&
                          !thumbnails_[size_t(b.id.index)].empty();
    for (int y = b.rect.y0; y < b.rect.y1; ++y)
      for (int x = b.rect.x0; x < b.rect.x1; ++x) {
        const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
        const double box = rounded_box(dx, dy, half - 0.5, target_ / 5.0);
        uint32_t& px = out[size_t(y - area_.y0) * size_t(w) + size_t(x - area_.x0)];
        px = mix(px, on ? graphite : face_edge, 0.5 - box);
        px = mix(px, base, 0.5 - (box + ring));
        if (pictured) {
          // The object's picture inside the face, clipped a pixel within its edge.
          const uint32_t t = thumbnails_[size_t(b.id.index)][size_t(y - b.rect.y0) * size_t(target_) + size_t(x - b.rect.x0)];
          px = mix(px, t, -0.5 - (box + ring));
          continue;
        }
        const P u{dx / (half * 0.8), dy / (half * 0.8)};
        double a = 0.5 - icon.distance(u) * half * 0.8;
        if (icon.fade) a *= 0.25 + 0.75 * (1 - (u.x + 1) / 2);
        px = mix(px, icon.color, a);
      }
  }
}

}  // namespace furrow::host
