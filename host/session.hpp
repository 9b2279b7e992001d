// One model in one view on one canvas: what every picture-making subcommand starts from.
//
// Everything that decides pixels goes through the fixed-point core, so a session given the same
// model, size, view and input produces the same framebuffer on every machine and however many
// threads render it.
#pragma once

#include <memory>

#include "device/canvas/canvas.hpp"
#include "device/render/render.hpp"
#include "host/model.hpp"
#include "host/values.hpp"

namespace furrow::host {

class Session {
 public:
  Session(Model model, Size size, ViewAngles view);
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  const Model& model() const { return model_; }
  const Camera& camera() const { return canvas_->camera(); }
  Canvas& canvas() { return *canvas_; }
  const Canvas& canvas() const { return *canvas_; }
  Size size() const { return {canvas_->width(), canvas_->height()}; }

  // Renders the whole background and composes the frame; threads <= 0: one per core.
  RenderStats render_background(int threads = 0);

 private:
  Model model_;
  std::unique_ptr<Canvas> canvas_;
};

}  // namespace furrow::host
