// The drawing's history: the strokes and clears of a visitor, in order, as skeletons (the
// drawing's truth), with an undo position. Undo and redo lay the ink again from the skeletons
// (the ink cleared, every entry still in force drawn anew, exactly as when drawn live) and hand
// the display only the region the entry touched.
//
// Memory: the entries' skeletons count against a bound (history_budget_bytes); past it, entries
// that can only be reached by redo go first, then what an old clear hid, then the oldest strokes
// stop being undoable (they stay, as the ink depends on them, but the bound counts the rest).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "device/canvas/canvas.hpp"
#include "device/stroke/stroke.hpp"

namespace furrow::host {

inline constexpr size_t history_budget_bytes = size_t(8) << 20;

class History {
 public:
  explicit History(size_t budget_bytes = history_budget_bytes) : budget_(budget_bytes) {}

  // A stroke drawn live (on the canvas already); forgets what redo could bring back.
  void add_stroke(const Stroke& stroke);
  // Clears the ink, as an entry of its own (undo brings the drawing back).
  void clear(Canvas& canvas);

  bool can_undo() const { return done_ > floor_; }
  bool can_redo() const { return done_ < entries_.size(); }
  // Each lays the ink again; false when there is nothing to undo (redo).
  bool undo(Canvas& canvas);
  bool redo(Canvas& canvas);
  // Forgets everything (a new visitor); the canvas is left as it is.
  void reset();

  // The strokes and stamps on the canvas now, in order (from the last clear in force): what a
  // turned view lays again.
  std::vector<const Stroke*> in_force() const;

  size_t bytes() const { return bytes_; }
  size_t entries() const { return entries_.size(); }
  size_t undoable() const { return done_ - floor_; }
  static size_t stroke_bytes(const Stroke& s) { return sizeof(Entry) - sizeof(Stroke) + furrow::stroke_bytes(s); }

 private:
  struct Entry {
    bool clears = false;
    Stroke stroke;
  };
  void redraw(Canvas& canvas, const Entry& changed);
  void keep_to_budget();
  Rect reach(const Canvas& canvas, const Entry& e) const;

  std::vector<Entry> entries_;
  size_t done_ = 0;   // entries_[0, done_) are in force
  size_t floor_ = 0;  // undo stops here
  size_t bytes_ = 0;
  size_t budget_;
};

}  // namespace furrow::host
