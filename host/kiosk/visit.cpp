#include "host/kiosk/visit.hpp"

namespace furrow::host {

bool Visit::apply(VisitAction&& a) {
  using Kind = VisitAction::Kind;
  switch (a.kind) {
    case Kind::stroke:
    case Kind::stamp: history().add_stroke(std::move(a.stroke)); return true;
    case Kind::clear: history().clear(); return true;
    case Kind::undo: history().undo(); return true;
    case Kind::redo: history().redo(); return true;
    case Kind::model: return show_model(a.model);
    case Kind::view: set_view(a.view); return true;
    case Kind::idle_reset: reset(); return true;
  }
  return false;
}

bool Visit::show_model(size_t model) {
  if (model >= histories_.size()) return false;
  model_ = model;
  view_.reset();
  return true;
}

void Visit::reset() {
  for (History& h : histories_) h.reset();
  underlay_bytes_ = 0;
  model_ = 0;
  view_.reset();
}

size_t Visit::bytes() const {
  size_t n = 0;
  for (const History& h : histories_) n += h.bytes();
  return n;
}

bool Visit::has_room() const {
  size_t firm = underlay_bytes_;
  for (const History& h : histories_) firm += h.firm_bytes();
  return firm < budget_;
}

bool Visit::make_room() {
  const auto room = [this] { return underlay_bytes_ + bytes() < budget_; };
  if (room()) return true;
  for (History& h : histories_) h.forget_redo();
  if (room()) return true;
  for (History& h : histories_) h.forget_hidden();
  return room();
}

}  // namespace furrow::host
