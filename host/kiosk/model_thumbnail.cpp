#include "host/kiosk/model_thumbnail.hpp"

#include "device/canvas/canvas.hpp"
#include "host/background_job.hpp"

namespace furrow::host {

std::vector<uint32_t> model_thumbnail(const Model& model, ViewAngles view, int side, int threads) {
  if (side <= 0) return {};
  const int big = side * 2;
  const Camera camera = Camera::framing(model.field(), view.yaw, view.pitch, big, big, Projection::perspective);
  Canvas canvas(model.field(), camera);
  {
    BackgroundJob job(canvas, threads);
    if (!job.wait()) return {};
  }
  const uint32_t* frame = canvas.framebuffer();
  std::vector<uint32_t> out(size_t(side) * size_t(side), 0);
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      uint32_t sum[3] = {0, 0, 0}, covered = 0;
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const int bx = x * 2 + dx, by = y * 2 + dy;
          if (canvas.surface_depth(bx, by).raw == depth_none) continue;
          const uint32_t p = frame[size_t(by) * size_t(big) + size_t(bx)];
          for (int c = 0; c < 3; ++c) sum[c] += (p >> (8 * c)) & 0xff;
          ++covered;
        }
      if (covered == 0) continue;
      uint32_t px = (covered * 255 / 4) << 24;
      for (int c = 0; c < 3; ++c) px |= (sum[c] / covered) << (8 * c);
      out[size_t(y) * size_t(side) + size_t(x)] = px;
    }
  return out;
}

}  // namespace furrow::host
