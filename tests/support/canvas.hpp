// Canvases ready to draw on, for the canvas and hatching tests.
#pragma once

#include <memory>

#include "device/canvas/canvas.hpp"

namespace furrow_test {

inline const furrow::Sphere unit_sphere({furrow::fx{}, furrow::fx{}, furrow::fx{}}, furrow::fx::from_int(1));

// A w x h canvas on `field`, the camera framing its box from yaw and pitch (degrees), the
// background drawn and nothing dirty yet.
inline std::unique_ptr<furrow::Canvas> drawn_canvas(const furrow::Field& field, furrow::fx yaw, furrow::fx pitch, int w,
                                                    int h) {
  const furrow::Camera cam = furrow::Camera::framing(field.bounds(), yaw, pitch, w, h);
  auto c = std::make_unique<furrow::Canvas>(field, cam);
  c->render_background_rows(0, h);
  c->finish_background();
  c->dirty().clear();
  return c;
}

}  // namespace furrow_test
