#include "host/kiosk/stamps.hpp"

#include <climits>

#include "device/lsystem/lsystem.hpp"
#include "host/hatch_options.hpp"

namespace furrow::host {

std::vector<Motif> builtin_stamp_motifs() {
  size_t n = 0;
  const BuiltinMotif* m = builtin_motifs(n);
  std::vector<Motif> out;
  for (size_t i = 0; i < n; ++i) out.push_back(load_motif(m[i].name, false));
  return out;
}

StampPainter::StampPainter(Canvas& canvas, const Model& model, VisitorTools& tools)
    : canvas_(canvas), model_(&model), tools_(tools), motifs_(builtin_stamp_motifs()) {
  tools_.set_stamp_target(this);
}

// The motif's own look (its line widths), one of it, an order finer, and a fifth of the object
// at the middle width (a tenth thin, two fifths wide): an ornament, not a hatching motif.
void StampPainter::place(int motif, const vec3& point, const vec3& normal, fx width_scale) {
  finish_growing();
  if (motif < 0 || size_t(motif) >= motifs_.size()) return;
  HatchOptionText text;
  text.motif = motifs_[size_t(motif)].name;
  params_ = resolve_hatch_params(text, *model_);
  fit_hatch_to_view(params_, *model_, canvas_.camera());
  params_.count = 1;
  params_.order += 1;
  params_.placed = true;
  params_.place_point = point;
  params_.place_normal = normal;
  params_.motif_size = model_->larger_side() * fx::ratio(1, 5) * width_scale;
  params_.tone = ToneMode::width;
  params_.style.color = tools_.strip().palette()[size_t(tools_.state().color)];
  growing_ = {};
  growing_.brush.style = params_.style;
  const Motif& m = motifs_[size_t(motif)];
  painter_ = m.is_polyline() ? std::make_unique<HatchPainter>(canvas_, m.polyline.data(), int(m.polyline.size()), params_)
                             : std::make_unique<HatchPainter>(canvas_, m.lsystem, params_);
}

// The stamp's skeleton as the canvas kept it, pressures and lifts final (tone and dashes were
// applied as it grew), so laying it again gives the same pixels; each increment is taken from
// an empty canvas skeleton (the points there are all kept elsewhere), which then keeps none.
bool StampPainter::grow(int step_budget) {
  if (!painter_) return false;
  canvas_.keep_skeleton(0);
  painter_->run(step_budget);
  keep_skeleton_since(canvas_, 0, growing_);
  canvas_.keep_skeleton(0);
  if (painter_->finished()) keep();
  return true;
}

// A frame's budget at a time, so no increment gives the canvas more than it keeps.
void StampPainter::finish_growing() {
  while (painter_) grow(HatchPainter::frame_budget);
}

void StampPainter::keep() {
  painter_.reset();
  Stroke s = std::move(growing_);
  growing_ = {};
  if (!s.points.empty()) tools_.stamped(s);
}

}  // namespace furrow::host
