#include "host/kiosk/tools.hpp"

#include <algorithm>

namespace furrow::host {

fx width_scale(int width) {
  static const fx scales[width_count] = {fx::ratio(1, 2), fx::from_int(1), fx::from_int(2)};
  return scales[width < 0 ? 0 : width >= width_count ? width_count - 1 : width];
}

VisitorTools::VisitorTools(Canvas& canvas, Size screen, const ToolsSetup& setup)
    : canvas_(canvas), strip_(screen, setup.strip), setup_(setup), visit_(size_t(std::max(1, setup.strip.models)), setup.drawing_budget_bytes) {
  refresh_state();
}

void VisitorTools::reset() {
  visit_.reset();
  commit(VisitAction{VisitAction::Kind::idle_reset, {}, 0, {}});
  refresh_state();
}

// Each action is done (the visit's bookkeeping, the ink), then committed.
void VisitorTools::commit(VisitAction action) {
  if (sink_) sink_(action);
}

void VisitorTools::refresh_state() {
  state_ = StripState{};
  state_.brush = int(setup_.first_brush);
  barrel_turn_ = false;
  touch_ = Touch::none;
  changed();
}

FeederHooks VisitorTools::feeder_hooks() {
  FeederHooks h;
  h.claims = [this](const gesture::GestureEvent& ev) { return claims(ev); };
  h.brush = [this](Brush& b, fx& spacing) { brush_for(b, spacing); };
  h.stroke_done = [this](const Stroke& s) {
    history().add_stroke(s);
    commit(VisitAction{VisitAction::Kind::stroke, s, 0, {}});
    changed();
  };
  h.gesture = [this](const gesture::GestureEvent& ev) { gesture(ev); };
  h.pad_action = [this](gesture::PadAction a) { pad(a); };
  return h;
}

void VisitorTools::stamped(const Stroke& skeleton) {
  history().add_stroke(skeleton);
  commit(VisitAction{VisitAction::Kind::stamp, skeleton, 0, {}});
  changed();
}

void VisitorTools::changed() {
  state_.model = int(visit_.model());
  state_.can_undo = history().can_undo();
  state_.can_redo = history().can_redo();
  state_.drawing_full = state_.drawing_full && !visit_.has_room();
  strip_changed_ = true;
}

bool VisitorTools::take_strip_changed() {
  const bool c = strip_changed_;
  strip_changed_ = false;
  return c;
}

// A touch on the strip is the strip's; one on the background turns the object (a tap there
// does nothing); on the object it turns, places a stamp or draws, when the drawing has room.
bool VisitorTools::claims(const gesture::GestureEvent& ev) {
  if (strip_.contains(ev.at.x, ev.at.y)) touch_ = Touch::strip;
  else if (turning() || (turn_ && on_background(ev.at.x, ev.at.y))) touch_ = Touch::turn;
  else if (state_.stamp) touch_ = Touch::stamp;
  else touch_ = Touch::none;
  // A stroke or a turn finishes a stamp still growing (a turn would leave it half on each view).
  if ((touch_ == Touch::none || touch_ == Touch::turn) && stamp_) stamp_->finish_growing();
  if (touch_ == Touch::none && state_.clear_armed) {
    state_.clear_armed = false;
    changed();
  }
  if (touch_ == Touch::turn && turn_) turn_->turn_begin(ev.at.x.to_int_floor(), ev.at.y.to_int_floor());
  if ((touch_ == Touch::none || touch_ == Touch::stamp) && !visit_.make_room()) {
    touch_ = Touch::full;
    state_.drawing_full = true;
    ++refused_;
    changed();
  }
  return touch_ != Touch::none;
}

bool VisitorTools::on_background(fx x, fx y) const {
  const int ix = x.to_int_floor(), iy = y.to_int_floor();
  if (ix < 0 || iy < 0 || ix >= canvas_.width() || iy >= canvas_.height()) return true;
  return canvas_.surface_depth(ix, iy).raw == depth_none;
}

// The picked brush (sized for the view), in the picked colour and width; the eraser end or the
// eraser tool erase.
void VisitorTools::brush_for(Brush& brush, fx& spacing) const {
  const BrushSetup b = make_brush(BrushKind(state_.brush), canvas_.field(), canvas_.camera());
  brush = b.brush;
  spacing = b.spacing;
  brush.style.color = strip_.palette()[size_t(state_.color)];
  brush.style.min_width = brush.style.min_width * width_scale(state_.width);
  brush.style.max_width = brush.style.max_width * width_scale(state_.width);
  brush.style.eraser = state_.eraser;
}

// Taps on the strip act; drags go to the turn; a tap on the object places the stamp; the
// barrel button undoes, or turns while it is held.
void VisitorTools::gesture(const gesture::GestureEvent& ev) {
  using gesture::GestureType;
  switch (ev.type) {
    case GestureType::stroke_point:
      if (touch_ == Touch::turn && turn_) turn_->turn_drag(ev.at.x.to_int_floor(), ev.at.y.to_int_floor());
      break;
    case GestureType::stroke_end:
      if (touch_ == Touch::turn && turn_) {
        visit_.set_view(turn_->turn_end(ev.at.x.to_int_floor(), ev.at.y.to_int_floor()));
        commit(VisitAction{VisitAction::Kind::view, {}, 0, *visit_.view()});
      }
      break;
    case GestureType::tap:
      if (touch_ == Touch::strip) {
        if (const auto id = strip_.hit(ev.at.x, ev.at.y)) pick(*id);
      } else if (touch_ == Touch::stamp && stamp_) {
        vec3 point, normal;
        if (canvas_.pick(ev.at.x, ev.at.y, point, normal)) stamp_->place(*state_.stamp, point, normal, width_scale(state_.width));
      }
      break;
    case GestureType::button_down:
      if (ev.button.group != gesture::ButtonGroup::stylus) break;
      if (setup_.barrel == BarrelAction::undo) act(ToolId{ToolKind::undo, 0});
      else barrel_turn_ = true;
      break;
    case GestureType::button_up:
      if (ev.button.group == gesture::ButtonGroup::stylus) barrel_turn_ = false;
      break;
    default: break;
  }
}

void VisitorTools::pick(ToolId id) {
  const bool was_armed = state_.clear_armed;
  state_.clear_armed = false;
  switch (id.kind) {
    case ToolKind::color: state_.color = id.index; state_.eraser = false; break;
    case ToolKind::width: state_.width = id.index; break;
    case ToolKind::brush: state_.brush = id.index; state_.eraser = false; state_.stamp.reset(); state_.turn = false; break;
    case ToolKind::stamp: state_.stamp = id.index; state_.eraser = false; state_.turn = false; break;
    case ToolKind::eraser: state_.eraser = !state_.eraser; state_.stamp.reset(); state_.turn = false; break;
    case ToolKind::turn: state_.turn = !state_.turn; state_.stamp.reset(); break;
    case ToolKind::clear:
      // The first tap only asks; the second, straight after, clears.
      if (was_armed) act(id);
      else state_.clear_armed = true;
      break;
    case ToolKind::undo:
    case ToolKind::redo: act(id); break;
    case ToolKind::model: show_model(id.index); break;
  }
  changed();
}

// Undo and redo that find nothing to do commit nothing.
void VisitorTools::act(ToolId id) {
  if (stamp_) stamp_->finish_growing();  // the history is laid again from finished entries
  using Kind = VisitAction::Kind;
  if (id.kind == ToolKind::undo && history().undo(canvas_)) commit(VisitAction{Kind::undo, {}, 0, {}});
  else if (id.kind == ToolKind::redo && history().redo(canvas_)) commit(VisitAction{Kind::redo, {}, 0, {}});
  else if (id.kind == ToolKind::clear) {
    history().clear(canvas_);
    commit(VisitAction{Kind::clear, {}, 0, {}});
  }
  changed();
}

// A frame control's action, as the strip's button would do it (a clear needs no second tap:
// the installation bound a control to it on purpose).
void VisitorTools::pad(gesture::PadAction action) {
  if (action == gesture::PadAction::undo) act(ToolId{ToolKind::undo, 0});
  else if (action == gesture::PadAction::redo) act(ToolId{ToolKind::redo, 0});
  else if (action == gesture::PadAction::clear) act(ToolId{ToolKind::clear, 0});
}

// Another model: a stamp growing finishes on the model it was placed on, then the model goes.
void VisitorTools::show_model(int model) {
  if (model < 0 || size_t(model) >= visit_.models() || size_t(model) == visit_.model()) return;
  if (stamp_) stamp_->finish_growing();
  visit_.show_model(size_t(model));
  commit(VisitAction{VisitAction::Kind::model, {}, uint32_t(model), {}});
  if (model_) model_->show_model(size_t(model));
}

}  // namespace furrow::host
