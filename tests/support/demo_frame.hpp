// A real frame: a builtin model at its preferred view, its background rendered and, when asked,
// the bundled demo recording drawn on it (for the PNG tests and benchmark).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "host/recordings.hpp"
#include "host/session.hpp"
#include "host/stroke_feeder.hpp"

namespace furrow_test {

struct Frame {
  std::string name;
  std::vector<uint32_t> pixels;  // 0xAARRGGBB, row-major
  int width, height;
};

inline Frame demo_frame(const std::string& model, bool demo, furrow::host::Size size) {
  using namespace furrow::host;
  Model m = Model::load(model);
  const ViewAngles view = m.preferred_view();
  Session s(std::move(m), size, view);
  s.render_background();
  if (demo) {
    StrokeFeeder f(open_embedded_demo(furrow::hal::ReplayOptions{furrow::hal::ReplayPace::fast}), size);
    f.play_to_end(s.canvas());
  }
  const furrow::Canvas& c = s.canvas();
  return Frame{model + (demo ? " + demo" : ""),
               std::vector<uint32_t>(c.framebuffer(), c.framebuffer() + size_t(c.width()) * c.height()), c.width(),
               c.height()};
}

}  // namespace furrow_test
