#include "host/kiosk/history.hpp"

#include <algorithm>

namespace furrow::host {

void History::add_stroke(const Stroke& stroke) {
  while (entries_.size() > done_) {
    bytes_ -= stroke_bytes(entries_.back().stroke);
    entries_.pop_back();
  }
  entries_.push_back(Entry{false, stroke});
  bytes_ += stroke_bytes(stroke);
  ++done_;
  keep_to_budget();
}

void History::clear(Canvas& canvas) {
  clear();
  canvas.clear_ink();
}

void History::clear() {
  while (entries_.size() > done_) {
    bytes_ -= stroke_bytes(entries_.back().stroke);
    entries_.pop_back();
  }
  entries_.push_back(Entry{true, {}});
  bytes_ += stroke_bytes(entries_.back().stroke);
  ++done_;
  keep_to_budget();
}

// An old clear hid everything before it: those entries are dropped with the clear's undo.
void History::keep_to_budget() {
  if (bytes_ <= budget_) return;
  size_t last_clear = 0;
  for (size_t i = 0; i < done_; ++i)
    if (entries_[i].clears) last_clear = i + 1;
  if (last_clear > 0) {
    for (size_t i = 0; i < last_clear; ++i) bytes_ -= stroke_bytes(entries_[i].stroke);
    entries_.erase(entries_.begin(), entries_.begin() + std::ptrdiff_t(last_clear));
    done_ -= last_clear;
    floor_ = floor_ > last_clear ? floor_ - last_clear : 0;
  }
  // The strokes that must stay for the ink: undo cannot reach below as many as exceed the bound.
  size_t kept = bytes_;
  while (floor_ < done_ && kept > budget_) kept -= stroke_bytes(entries_[floor_++].stroke);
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
  done_ = floor_ = bytes_ = 0;
}

// The pixels a stroke's ink can cover: its projected skeleton, padded by its widest line.
Rect History::reach(const Canvas& canvas, const Entry& e) const {
  if (e.clears || e.stroke.points.empty()) return Rect{0, 0, canvas.width(), canvas.height()};
  int x0 = INT32_MAX, y0 = INT32_MAX, x1 = INT32_MIN, y1 = INT32_MIN;
  for (const StrokePoint& p : e.stroke.points) {
    const Projected s = canvas.camera().project(p.point);
    x0 = std::min(x0, s.x.to_int_floor());
    y0 = std::min(y0, s.y.to_int_floor());
    x1 = std::max(x1, s.x.to_int_floor() + 1);
    y1 = std::max(y1, s.y.to_int_floor() + 1);
  }
  const int pad = e.stroke.brush.style.max_width.to_int_floor() * 3 + 16;  // the eraser end erases wider
  return rect_intersection(Rect{x0 - pad, y0 - pad, x1 + pad, y1 + pad}, Rect{0, 0, canvas.width(), canvas.height()});
}

std::vector<const Stroke*> History::in_force() const {
  size_t from = 0;
  for (size_t i = 0; i < done_; ++i)
    if (entries_[i].clears) from = i + 1;
  std::vector<const Stroke*> out;
  for (size_t i = from; i < done_; ++i) out.push_back(&entries_[i].stroke);
  return out;
}

void History::lay_ink(Canvas& canvas) const {
  canvas.clear_ink();
  for (const Stroke* s : in_force()) draw_stroke(canvas, *s);
}

// The ink laid again from the last clear in force; only the changed entry's pixels go to the
// display (the rest came out as they were).
void History::redraw(Canvas& canvas, const Entry& changed) {
  lay_ink(canvas);
  canvas.dirty().clear();
  canvas.dirty().add(reach(canvas, changed));
}

}  // namespace furrow::host
