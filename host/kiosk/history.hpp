// The drawing's history: the strokes and clears of a visitor, in order, as skeletons (the
// drawing's truth), with an undo position. Undo and redo lay the ink again from the skeletons,
// only in the region the entry touched: the ink there is cleared and the strokes in force that
// reach into it are drawn anew, clipped to it, in order, so every pixel comes out exactly as if
// the whole drawing had been laid again; the display gets only that region. Undoing a clear
// lays everything again.
//
// Under the entries may lie ink that is not the visitor's to undo (the kiosk's hatching, as its
// skeleton): laid first whenever the ink is laid again, gone with a clear like the rest.
//
// Memory: the visit holds every model's history within one bound (visit.hpp): it asks each
// history to let go of what only redo could bring back, then of what an old clear hid, and past
// that no stroke begins until undo or clear makes room. Everything in force can be undone.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "device/canvas/canvas.hpp"
#include "device/stroke/stroke.hpp"

namespace furrow::host {

// Appends to `into` the skeleton points `canvas` kept from index `from` on, pressures and lifts
// final (tone and dashes were applied as they were drawn), so laying `into` again on the same
// view gives the same pixels.
void keep_skeleton_since(const Canvas& canvas, int from, Stroke& into);
// Ink kept as skeleton pieces (the kiosk's hatching): each piece starts at a pen lift, once the
// one before holds underlay_piece_points, so undo lays again only the pieces that reach its
// region, with the same pixels (a lift ends the ink's stroke anyway).
using Underlay = std::vector<Stroke>;
inline constexpr size_t underlay_piece_points = 128;
// keep_skeleton_since for an underlay laid with `brush`.
void keep_skeleton_pieces(const Canvas& canvas, int from, const Brush& brush, Underlay& pieces);
// The brush such a skeleton is laid again with: the pen of `drawn`; a colour tone is taken
// anew on each view (a width tone is in the pressures already).
Brush skeleton_brush(const Brush& drawn);

class History {
 public:
  // A stroke drawn live (on the canvas already); forgets what redo could bring back.
  void add_stroke(const Stroke& stroke) { add_stroke(Stroke(stroke)); }
  void add_stroke(Stroke&& stroke);
  // Clears the ink, as an entry of its own (undo brings the drawing back).
  void clear(Canvas& canvas);

  bool can_undo() const { return done_ > 0; }
  bool can_redo() const { return done_ < entries_.size(); }
  // Each lays the ink again; false when there is nothing to undo (redo).
  bool undo(Canvas& canvas);
  bool redo(Canvas& canvas);
  // The same bookkeeping without the ink (a drawing rebuilt from the journal, laid once after).
  void clear();
  bool undo();
  bool redo();
  // The ink cleared and every entry in force drawn anew, as undo does.
  void lay_ink(Canvas& canvas) const;
  // Forgets everything (a new visitor); the canvas is left as it is.
  void reset();
  // Memory back, the ink unchanged: the entries only redo could bring back, and the entries an
  // old clear hid (that clear can no longer be undone).
  void forget_redo();
  void forget_hidden();

  // The strokes and stamps on the canvas now, in order (from the last clear in force; the
  // underlay first when no clear is in force): what a turned view lays again.
  std::vector<const Stroke*> in_force() const;
  // `under` (or nothing) lies under the entries; it must outlive the history, and may grow.
  void set_underlay(const Underlay* under) { under_ = under; }
  // Strokes the last undo or redo laid again (those reaching into its region).
  size_t relaid() const { return relaid_; }

  size_t bytes() const { return bytes_; }
  // What forget_redo and forget_hidden would leave.
  size_t firm_bytes() const;
  size_t entries() const { return entries_.size(); }
  size_t undoable() const { return done_; }
  static size_t stroke_bytes(const Stroke& s) { return sizeof(Entry) - sizeof(Stroke) + furrow::stroke_bytes(s); }

 private:
  struct Entry {
    bool clears = false;
    Stroke stroke;
  };
  void redraw(Canvas& canvas, const Entry& changed);
  size_t last_clear_in_force() const;

  std::vector<Entry> entries_;
  size_t done_ = 0;  // entries_[0, done_) are in force
  size_t bytes_ = 0;
  const Underlay* under_ = nullptr;
  size_t relaid_ = 0;
};

}  // namespace furrow::host
