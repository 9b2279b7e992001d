// One model in one view on one canvas: what every picture-making subcommand starts from. The
// kiosk may list more models, one shown at a time on the same canvas.
//
// Everything that decides pixels goes through the fixed-point core, so a session given the same
// model, size, view and input produces the same framebuffer on every machine and however many
// threads render it.
#pragma once

#include <memory>
#include <vector>

#include "device/canvas/canvas.hpp"
#include "device/render/render.hpp"
#include "host/model.hpp"
#include "host/values.hpp"

namespace furrow::host {

class Session {
 public:
  Session(Model model, Size size, ViewAngles view, const CanvasLimits& limits = {});
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // Another model the canvas can show (in `view` when shown); its place in the list is
  // models() - 1 after.
  void add_model(Model model, ViewAngles view);
  size_t models() const { return models_.size(); }
  size_t shown() const { return shown_; }
  // The canvas shows model `index` in its starting view, without ink: its background must be
  // rendered again. False for an index not listed.
  bool show_model(size_t index);

  const Model& model() const { return models_[shown_]; }
  const Model& model(size_t index) const { return models_[index]; }
  const Camera& camera() const { return canvas_->camera(); }
  Canvas& canvas() { return *canvas_; }
  const Canvas& canvas() const { return *canvas_; }
  Size size() const { return {canvas_->width(), canvas_->height()}; }
  // The starting view of the model shown, and of model `index`.
  ViewAngles view() const { return views_[shown_]; }
  ViewAngles view_of(size_t index) const { return views_[index]; }

  // Renders the whole background and composes the frame; threads <= 0: one per core.
  RenderStats render_background(int threads = 0);

 private:
  Camera framing(size_t index, Size size) const;

  std::vector<Model> models_;  // list them all before handing out model() references
  std::vector<ViewAngles> views_;
  size_t shown_ = 0;
  std::unique_ptr<Canvas> canvas_;
};

}  // namespace furrow::host
