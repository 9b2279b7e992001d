// The visitor's tools: taps on the tool strip pick a colour, a width, a brush, a stamp, the
// eraser or the turn tool, or act (undo, redo, clear on a second tap); strokes are drawn with
// what was picked and kept in the history; the barrel button undoes or turns. Everything is
// driven by the pen's gestures (FeederHooks), so a recording plays the same on every machine.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "host/brushes.hpp"
#include "host/kiosk/history.hpp"
#include "host/kiosk/orbit.hpp"
#include "host/kiosk/tool_strip.hpp"
#include "host/kiosk/visit.hpp"
#include "host/stroke_feeder.hpp"

namespace furrow::host {

enum class BarrelAction : uint8_t { undo, turn };

// Where the object's turning goes: drags that start on the background, and drags on the object
// while the turn tool is picked (or the barrel button is held, when it turns): the kiosk loop's
// turning.
using TurnTarget = Turner;

// Where a stamp goes: a tap on the object with a stamp picked (its motif, the tapped surface
// point, the current width's scale).
class StampTarget {
 public:
  virtual ~StampTarget() = default;
  virtual void place(int motif, const vec3& point, const vec3& normal, fx width_scale) = 0;
  // A stroke begins: a stamp still growing finishes at once.
  virtual void finish_growing() = 0;
};

// Where another model goes on screen: a tap on its target (the kiosk loop renders it, in its
// starting view, and lays its own drawing again).
class ModelTarget {
 public:
  virtual ~ModelTarget() = default;
  virtual void show_model(size_t model) = 0;
};

// Widths: thin, the brush's own, wide.
inline constexpr int width_count = 3;
fx width_scale(int width);

struct ToolsSetup {
  StripSpec strip;
  BarrelAction barrel = BarrelAction::undo;
  BrushKind first_brush = BrushKind::plain;
  size_t drawing_budget_bytes = visit_drawing_budget_bytes;  // every model's drawing together
};

class VisitorTools {
 public:
  // `canvas` must outlive the tools; the hooks given by feeder_hooks() call into them.
  VisitorTools(Canvas& canvas, Size screen, const ToolsSetup& setup);

  // What the feeder must call (put them in its FeederOptions).
  FeederHooks feeder_hooks();

  void pick(ToolId id);
  const ToolStrip& strip() const { return strip_; }
  const StripState& state() const { return state_; }
  // The strip's look changed since the last call (the display's overlay wants painting).
  bool take_strip_changed();
  // The shown model's history.
  History& history() { return visit_.history(); }
  const History& history() const { return visit_.history(); }
  bool turning() const { return state_.turn || barrel_turn_; }

  void set_turn_target(TurnTarget* t) { turn_ = t; }
  void set_stamp_target(StampTarget* s) { stamp_ = s; }
  void set_model_target(ModelTarget* m) { model_ = m; }
  // The picture on a model's target (ToolStrip::set_thumbnail).
  void set_model_picture(int model, std::vector<uint32_t> pixels) {
    strip_.set_thumbnail(model, std::move(pixels));
    changed();
  }
  // Told of every committed action (the journal).
  void set_action_sink(ActionSink sink) { sink_ = std::move(sink); }
  // The visitor's drawings on every model. A restart applies the journal's actions to it, shows
  // the model and view they end on, lays the ink and calls changed().
  Visit& visit() { return visit_; }
  const Visit& visit() const { return visit_; }
  // Strokes and stamps refused because the drawing was at its bound (since the start).
  uint64_t refused() const { return refused_; }
  // A stamp finished growing: it joins the history.
  void stamped(const Stroke& skeleton);
  // The strip is shown anew (the display lost it).
  void changed();
  // A new visitor: every drawing forgotten, the first model and tools picked again (the canvas
  // is the caller's); committed as the idle reset.
  void reset();

 private:
  bool claims(const gesture::GestureEvent& ev);
  bool on_background(fx x, fx y) const;
  void brush_for(Brush& brush, fx& spacing) const;
  void gesture(const gesture::GestureEvent& ev);
  void act(ToolId id);
  void pad(gesture::PadAction action);
  void show_model(int model);
  void commit(VisitAction action);
  void refresh_state();

  Canvas& canvas_;
  ToolStrip strip_;
  ToolsSetup setup_;
  StripState state_;
  Visit visit_;
  TurnTarget* turn_ = nullptr;
  StampTarget* stamp_ = nullptr;
  ModelTarget* model_ = nullptr;
  ActionSink sink_;
  bool strip_changed_ = true;
  bool barrel_turn_ = false;
  uint64_t refused_ = 0;
  // full: a stroke or stamp refused, the drawing being at its bound.
  enum class Touch : uint8_t { none, strip, turn, stamp, full } touch_ = Touch::none;
};

}  // namespace furrow::host
