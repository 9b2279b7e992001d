// Stamps: the paper's interactive placement. A motif picked on the strip and a tap on the object
// grow that motif there, its master frame (start point, normal, the view-up heading) at the
// tapped surface point, a frame's budget of turtle steps per frame. Its size follows the width
// picked; a stroke begun while it grows finishes it at once. A finished stamp joins the history
// as a skeleton like a stroke's, so undo and redo lay it again.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "device/hatch/hatch.hpp"
#include "host/kiosk/tools.hpp"
#include "host/model.hpp"
#include "host/motif_file.hpp"

namespace furrow::host {

// The builtin motifs in the strip's order (meander, dragon, hilbert, gosper, sierpinski, koch).
std::vector<Motif> builtin_stamp_motifs();

class StampPainter final : public StampTarget {
 public:
  // Everything given must outlive the painter.
  StampPainter(Canvas& canvas, const Model& model, VisitorTools& tools);

  void place(int motif, const vec3& point, const vec3& normal, fx width_scale) override;
  void finish_growing() override;
  // One frame's budget of the growing stamp; false when none grows.
  bool grow(int step_budget = HatchPainter::frame_budget);
  bool growing() const { return painter_ != nullptr; }
  // The skeleton of the stamp under way, so far (the canvas keeps none of it).
  const Stroke& growing_skeleton() const { return growing_; }
  // A new visitor: a stamp still growing is dropped.
  void reset() { painter_.reset(); }
  // Another model shown (a stamp growing was finished on the one before).
  void set_model(const Model& model) { model_ = &model; }

 private:
  void keep();

  Canvas& canvas_;
  const Model* model_;
  VisitorTools& tools_;
  std::vector<Motif> motifs_;
  std::unique_ptr<HatchPainter> painter_;
  HatchParams params_;
  Stroke growing_;
};

}  // namespace furrow::host
