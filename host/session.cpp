#include "host/session.hpp"

#include "host/background_job.hpp"

namespace furrow::host {

Session::Session(Model model, Size size, ViewAngles view) : model_(std::move(model)) {
  const Camera camera =
      Camera::framing(model_.field(), view.yaw, view.pitch, size.width, size.height, Projection::perspective);
  canvas_ = std::make_unique<Canvas>(model_.field(), camera);
}

RenderStats Session::render_background(int threads) {
  BackgroundJob job(*canvas_, threads);
  job.wait();
  return job.stats();
}

}  // namespace furrow::host
