#include "host/session.hpp"

#include "host/background_job.hpp"

namespace furrow::host {

Session::Session(Model model, Size size, ViewAngles view, const CanvasLimits& limits) {
  models_.push_back(std::move(model));
  views_.push_back(view);
  canvas_ = std::make_unique<Canvas>(models_[0].field(), framing(0, size), limits);
}

Camera Session::framing(size_t index, Size size) const {
  const ViewAngles v = views_[index];
  return Camera::framing(models_[index].field(), v.yaw, v.pitch, size.width, size.height, Projection::perspective);
}

// A Model keeps its field where it is when it moves, so the canvas's stays valid as the list grows.
void Session::add_model(Model model, ViewAngles view) {
  models_.push_back(std::move(model));
  views_.push_back(view);
}

bool Session::show_model(size_t index) {
  if (index >= models_.size()) return false;
  shown_ = index;
  canvas_->set_scene(models_[index].field(), framing(index, size()));
  return true;
}

RenderStats Session::render_background(int threads) {
  BackgroundJob job(*canvas_, threads);
  job.wait();
  return job.stats();
}

}  // namespace furrow::host
