// The unaccelerated reference renderer for tests and benchmarks: every pixel marches its own ray
// from its box entry to its box exit, with the renderer's march and shading.
#include "device/render/render.hpp"
#include "device/render/render_internal.hpp"

namespace furrow {
using namespace render_detail;

bool render_rows_reference(const Field& field, const Camera& camera, SurfaceBuffers& out, int row_begin,
                           int row_end, RenderStats* stats) {
  if (!buffers_fit(camera, out)) return false;
  if (row_begin < out.row0) row_begin = out.row0;
  if (row_end > out.row0 + out.rows) row_end = out.row0 + out.rows;
  const View v = make_view(field, camera);
  RenderStats s;
  for (int y = row_begin; y < row_end; ++y) {
    for (int x = 0; x < out.width; ++x) {
      const Ray r = camera.ray(pixel_centre(x), pixel_centre(y));
      fx t_near, t_far;
      if (!ray_box(r, v.box, t_near, t_far)) {
        write_miss(v, out, x, y);
        continue;
      }
      ++s.rays;
      const SurfaceHit sh = march_refined(field, v.safe_distance, r, t_near, t_far, v.tol.min_step, v.tol.tolerance, true);
      const Hit& h = sh.hit;
      s.field_evaluations += uint64_t(h.steps);
      s.refine_evaluations += uint64_t(h.refine_steps);
      if (h.hit) {
        write_hit(v, out, x, y, r, sh, s);
      } else {
        write_miss(v, out, x, y);
      }
    }
  }
  if (stats) *stats += s;
  return true;
}

}  // namespace furrow
