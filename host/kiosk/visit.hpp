// A visitor's drawing across the listed models: one history per model, the model shown and the
// view it is turned to, changed only by committed actions. The tools apply each action live
// (and lay the ink); a restart applies the journal's actions in order (bookkeeping only) and
// then lays the ink once, so undo and redo go on exactly as before.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "device/stroke/stroke.hpp"
#include "host/kiosk/history.hpp"
#include "host/values.hpp"

namespace furrow::host {

// One committed action. The kinds' numbers are the journal's record types.
struct VisitAction {
  enum class Kind : uint8_t { stroke = 2, clear = 3, stamp = 4, undo = 5, redo = 6, model = 7, view = 8, idle_reset = 9 };
  Kind kind = Kind::stroke;
  Stroke stroke;       // stroke, stamp: the skeleton
  uint32_t model = 0;  // model: its place in the list
  ViewAngles view{};   // view: where the turn was released
};

// The kiosk's drawing, the visitor's on every model (each history's skeletons, what redo could
// bring back included) and the hatching's under it, is held within this many bytes; a stroke or
// stamp begins only while there is room, and the hatching stops at it.
// At 48 bytes a skeleton point that is about 65,000 points: at 1080p, 249 of the wavy strokes
// about 290 pixels across of `furrow-make-demo --full-drawing` (README.md). The stroke being drawn is bounded by the feeder
// (FeederOptions::max_stroke_points), so the drawing never holds more than the two together.
inline constexpr size_t visit_drawing_budget_bytes = size_t(3) << 20;

// Told of each action once the kiosk has committed it (the journal makes it durable).
using ActionSink = std::function<void(const VisitAction&)>;

class Visit {
 public:
  explicit Visit(size_t models = 1, size_t budget_bytes = visit_drawing_budget_bytes)
      : histories_(models < 1 ? 1 : models), budget_(budget_bytes) {}

  History& history() { return histories_[model_]; }
  const History& history() const { return histories_[model_]; }
  const History& history(size_t model) const { return histories_[model]; }
  size_t model() const { return model_; }
  size_t models() const { return histories_.size(); }
  // Where the shown model is turned to; unset: its starting view.
  const std::optional<ViewAngles>& view() const { return view_; }

  // The bookkeeping of `a` (no ink laid); false for one that names a model not listed.
  bool apply(const VisitAction& a) { return apply(VisitAction(a)); }
  bool apply(VisitAction&& a);  // its stroke moved into the history
  // Another model shown, in its starting view, its own drawing kept.
  bool show_model(size_t model);
  void set_view(ViewAngles view) { view_ = view; }
  // A new visitor: every drawing forgotten, the first model in its starting view.
  void reset();

  // Every model's drawing, and its bound.
  size_t bytes() const;
  // The hatching's skeleton under the drawing counts against the same bound.
  void set_underlay_bytes(size_t bytes) { underlay_bytes_ = bytes; }
  size_t underlay_bytes() const { return underlay_bytes_; }
  size_t budget() const { return budget_; }
  // Room for another stroke or stamp: when the drawing is at its bound, what only redo could
  // bring back goes (every model's), then what an old clear hid. False when what is in force
  // fills the bound by itself: undo or clear must make room.
  bool make_room();
  // make_room would succeed.
  bool has_room() const;

 private:
  std::vector<History> histories_;
  size_t model_ = 0;
  std::optional<ViewAngles> view_;
  size_t budget_;
  size_t underlay_bytes_ = 0;
};

}  // namespace furrow::host
