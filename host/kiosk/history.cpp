#include "host/kiosk/history.hpp"

#include <algorithm>

namespace furrow::host {

namespace {
StrokePoint kept(const SkeletonPoint& s) {
  StrokePoint p;
  static_cast<SkeletonPoint&>(p) = s;
  return p;
}
}  // namespace

void keep_skeleton_since(const Canvas& canvas, int from, Stroke& into) {
  const std::vector<SkeletonPoint>& sk = canvas.skeleton();
  for (size_t i = size_t(from < 0 ? 0 : from); i < sk.size(); ++i) into.points.push_back(kept(sk[i]));
}

void keep_skeleton_pieces(const Canvas& canvas, int from, const Brush& brush, Underlay& pieces) {
  const std::vector<SkeletonPoint>& sk = canvas.skeleton();
  for (size_t i = size_t(from < 0 ? 0 : from); i < sk.size(); ++i) {
    if (pieces.empty() || (!sk[i].pen_down && pieces.back().points.size() >= underlay_piece_points))
      pieces.push_back(Stroke{brush, 0, {}});
    pieces.back().points.push_back(kept(sk[i]));
  }
}

Brush skeleton_brush(const Brush& drawn) {
  Brush b;
  b.style = drawn.style;
  if (drawn.tone == ToneMode::color) {
    b.tone = ToneMode::color;
    b.tone_source = drawn.tone_source;
  }
  return b;
}

void History::add_stroke(Stroke&& stroke) {
  forget_redo();
  bytes_ += stroke_bytes(stroke);
  entries_.push_back(Entry{false, std::move(stroke)});
  ++done_;
}

void History::clear(Canvas& canvas) {
  clear();
  canvas.clear_ink();
}

void History::clear() {
  forget_redo();
  entries_.push_back(Entry{true, {}});
  bytes_ += stroke_bytes(entries_.back().stroke);
  ++done_;
}

void History::forget_redo() {
  while (entries_.size() > done_) {
    bytes_ -= stroke_bytes(entries_.back().stroke);
    entries_.pop_back();
  }
}

// Past the last clear in force, or 0.
size_t History::last_clear_in_force() const {
  size_t last = 0;
  for (size_t i = 0; i < done_; ++i)
    if (entries_[i].clears) last = i + 1;
  return last;
}

size_t History::firm_bytes() const {
  size_t n = 0;
  for (size_t i = last_clear_in_force(); i < done_; ++i) n += stroke_bytes(entries_[i].stroke);
  return n;
}

// An old clear hid everything before it: those entries go with the clear's undo.
void History::forget_hidden() {
  const size_t last = last_clear_in_force();
  if (last == 0) return;
  for (size_t i = 0; i < last; ++i) bytes_ -= stroke_bytes(entries_[i].stroke);
  entries_.erase(entries_.begin(), entries_.begin() + std::ptrdiff_t(last));
  done_ -= last;
}

bool History::undo() {
  if (!can_undo()) return false;
  --done_;
  return true;
}

bool History::redo() {
  if (!can_redo()) return false;
  ++done_;
  return true;
}

bool History::undo(Canvas& canvas) {
  if (!undo()) return false;
  redraw(canvas, entries_[done_]);
  return true;
}

bool History::redo(Canvas& canvas) {
  if (!redo()) return false;
  redraw(canvas, entries_[done_ - 1]);
  return true;
}

void History::reset() {
  entries_.clear();
  done_ = bytes_ = 0;
}

namespace {

// The pixels a stroke's ink can cover: its projected skeleton, padded by its widest line.
Rect reach(const Canvas& canvas, const Stroke& stroke) {
  const Rect frame{0, 0, canvas.width(), canvas.height()};
  int x0 = INT32_MAX, y0 = INT32_MAX, x1 = INT32_MIN, y1 = INT32_MIN;
  for (const StrokePoint& p : stroke.points) {
    const Projected s = canvas.camera().project(p.point);
    x0 = std::min(x0, s.x.to_int_floor());
    y0 = std::min(y0, s.y.to_int_floor());
    x1 = std::max(x1, s.x.to_int_floor() + 1);
    y1 = std::max(y1, s.y.to_int_floor() + 1);
  }
  if (x1 < x0) return {};
  const int pad = stroke.brush.style.max_width.to_int_floor() * 3 + 16;  // the eraser end erases wider
  return rect_intersection(Rect{x0 - pad, y0 - pad, x1 + pad, y1 + pad}, frame);
}

}  // namespace

std::vector<const Stroke*> History::in_force() const {
  const size_t from = last_clear_in_force();
  std::vector<const Stroke*> out;
  if (from == 0 && under_)
    for (const Stroke& piece : *under_) out.push_back(&piece);
  for (size_t i = from; i < done_; ++i) out.push_back(&entries_[i].stroke);
  return out;
}

// Every stroke in force laid again on clean ink (a restored journal, another model shown).
void History::lay_ink(Canvas& canvas) const {
  canvas.clear_ink();
  for (const Stroke* s : in_force()) lay_stroke(canvas, *s);
  canvas.flush();
}

// Only the changed entry's region is laid again (a clear's is the frame: everything is), and
// only that region goes to the display.
void History::redraw(Canvas& canvas, const Entry& changed) {
  const Rect frame{0, 0, canvas.width(), canvas.height()};
  const Rect region = changed.clears ? frame : reach(canvas, changed.stroke);
  const std::vector<const Stroke*> strokes = in_force();
  relaid_ = 0;
  if (region == frame || canvas.banded()) {
    canvas.clear_ink();
    for (const Stroke* s : strokes) lay_stroke(canvas, *s);
    relaid_ = strokes.size();
  } else {
    // The skeletons are the history's: the canvas keeps none of what is laid again.
    const int kept = canvas.skeleton_size();
    canvas.clear_ink(region);
    canvas.clip_ink(region);
    for (const Stroke* s : strokes) {
      if (rect_intersection(reach(canvas, *s), region).empty()) continue;
      lay_stroke(canvas, *s);
      ++relaid_;
    }
    canvas.unclip_ink();
    canvas.keep_skeleton(kept);
  }
  canvas.flush();
  canvas.dirty().clear();
  canvas.dirty().add(region);
}

}  // namespace furrow::host
