// Motif hatching: motifs are walked on the surface from visible start points, the work is the
// same however it is split into increments (long walks are cut between sub-steps, and no
// increment walks more sub-steps than its budget), it is deterministic per seed, cancellable,
// and the tone rules pick where hatching goes.
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
// cmocka 1.1 declares most of its API without C linkage.
extern "C" {
#include <cmocka.h>
}

#include <fstream>
#include <string>

#include "device/hatch/hatch.hpp"
#include "host/frame_hash.hpp"
#include "host/hatch_options.hpp"
#include "host/session.hpp"
#include "tests/support/canvas.hpp"
#include "tests/support/fixed_double.hpp"

using namespace furrow;
using furrow_test::to_d;
using furrow_test::unit_sphere;

namespace {

constexpr int W = 240, H = 180;
std::unique_ptr<Canvas> make_canvas() {
  return furrow_test::drawn_canvas(unit_sphere, fx::from_int(10), fx::from_int(10), W, H);
}

HatchParams small_params() {
  HatchParams p;
  p.count = 12;
  p.order = 2;
  p.motif_size = fx::ratio(1, 3);
  p.turtle.max_substep = fx::ratio(1, 64);
  return p;
}

LSystem motif(const char* name) {
  LSystem l;
  assert_false(bool(builtin_lsystem(name, l)));
  return l;
}

void motifs_lie_on_the_surface(void**) {
  auto c = make_canvas();
  const LSystem l = motif("hilbert");
  HatchPainter p(*c, l, small_params());
  while (!p.finished()) p.run(500);
  assert_int_equal(p.progress().motifs_done + p.progress().motifs_skipped, 12);
  assert_true(p.progress().motifs_done >= 6);
  assert_true(c->skeleton_size() > 200);
  for (const SkeletonPoint& s : c->skeleton()) {
    const double r = std::sqrt(to_d(s.point.x) * to_d(s.point.x) + to_d(s.point.y) * to_d(s.point.y) + to_d(s.point.z) * to_d(s.point.z));
    assert_true(std::fabs(r - 1.0) < 0.003);
  }
  // A Hilbert motif of order 2 is 15 steps of motif_size / extent (extent 3 steps).
  const fx extent = p.motif_extent();
  assert_int_equal(extent.raw, fx::from_int(3).raw);
}

void increments_do_not_change_the_picture(void**) {
  const LSystem l = motif("gosper");
  auto a = make_canvas(), b = make_canvas();
  HatchPainter pa(*a, l, small_params()), pb(*b, l, small_params());
  int increments = 0;
  while (!pa.finished()) {
    const Rect r = pa.run(37);
    (void)r;
    ++increments;
  }
  while (!pb.finished()) pb.run(1000000);
  assert_true(increments > 10);
  assert_memory_equal(a->framebuffer(), b->framebuffer(), size_t(W) * H * 4);
  assert_int_equal(a->skeleton_size(), b->skeleton_size());
}

void budget_bounds_every_increment(void**) {
  // A meander band: each repeat walks a whole motif width in one command, dozens of sub-steps.
  const LSystem l = motif("meander");
  auto a = make_canvas(), b = make_canvas();
  HatchParams params = small_params();
  params.order = 6;
  params.count = 6;
  params.turtle.max_substep = fx::ratio(1, 512);
  HatchPainter pa(*a, l, params), pb(*b, l, params);
  uint64_t before = 0;
  int increments = 0;
  while (!pa.finished()) {
    pa.run(5);
    const uint64_t now = pa.progress().turtle_steps;
    assert_true(now - before <= 5);
    before = now;
    ++increments;
  }
  while (!pb.finished()) pb.run(1000000);
  assert_true(before > 500);
  assert_true(increments > int(before / 5));
  assert_int_equal(pa.progress().turtle_steps, pb.progress().turtle_steps);
  assert_memory_equal(a->framebuffer(), b->framebuffer(), size_t(W) * H * 4);
}

void increments_report_what_they_changed(void**) {
  const LSystem l = motif("dragon");
  auto c = make_canvas();
  HatchPainter p(*c, l, small_params());
  std::vector<uint32_t> before(c->framebuffer(), c->framebuffer() + W * H);
  while (!p.finished()) {
    const Rect r = p.run(50);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const uint32_t now = c->framebuffer()[y * W + x];
        if (now != before[y * W + x]) {
          assert_true(x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1);
          before[y * W + x] = now;
        }
      }
  }
}

void seed_decides_and_repeats(void**) {
  const LSystem l = motif("sierpinski");
  auto a = make_canvas(), b = make_canvas(), e = make_canvas();
  HatchParams pa = small_params(), pe = small_params();
  pe.seed = 7;
  HatchPainter x(*a, l, pa), y(*b, l, pa), z(*e, l, pe);
  while (!x.finished()) x.run(400);
  while (!y.finished()) y.run(400);
  while (!z.finished()) z.run(400);
  assert_memory_equal(a->framebuffer(), b->framebuffer(), size_t(W) * H * 4);
  assert_memory_not_equal(a->framebuffer(), e->framebuffer(), size_t(W) * H * 4);
}

void cancel_stops_painting(void**) {
  const LSystem l = motif("koch");
  auto c = make_canvas();
  HatchParams params = small_params();
  params.count = 1000;
  HatchPainter p(*c, l, params);
  p.run(100);
  p.cancel();
  const int points = c->skeleton_size();
  const Rect r = p.run(100000);
  assert_true(r.empty());
  assert_int_equal(c->skeleton_size(), points);
  assert_true(p.finished());
  assert_true(p.progress().motifs_done < 1000);
}

void threshold_hatches_only_the_dark(void**) {
  const LSystem l = motif("meander");
  auto c = make_canvas();
  HatchParams params = small_params();
  params.tone = ToneMode::threshold;
  params.threshold = fx::ratio(1, 2);
  params.count = 20;
  params.attempts_per_motif = 32;
  HatchPainter p(*c, l, params);
  while (!p.finished()) p.run(1000);
  assert_true(p.progress().motifs_done > 0);
  // Every motif starts (pen up) where 1 - n.v > 1/2: the rim of the sphere as seen.
  const vec3 eye = c->camera().eye();
  int starts = 0;
  for (const SkeletonPoint& s : c->skeleton()) {
    if (s.pen_down) continue;
    const double ex = to_d(eye.x) - to_d(s.point.x), ey = to_d(eye.y) - to_d(s.point.y), ez = to_d(eye.z) - to_d(s.point.z);
    const double el = std::sqrt(ex * ex + ey * ey + ez * ez);
    const double ndv = (to_d(s.normal.x) * ex + to_d(s.normal.y) * ey + to_d(s.normal.z) * ez) / el;
    assert_true(1.0 - ndv > 0.5 - 0.01);
    ++starts;
  }
  assert_true(starts >= p.progress().motifs_done);
}

void polyline_motif_is_walked(void**) {
  // A hand-drawn square: four sides of 1 unit with left turns.
  const fx q = fx_half_pi;
  const PolylineStep square[] = {{fx{}, 1_fx}, {q, 1_fx}, {q, 1_fx}, {q, 1_fx}};
  auto c = make_canvas();
  HatchParams params = small_params();
  params.count = 3;
  params.motif_size = fx::ratio(1, 4);
  HatchPainter p(*c, square, 4, params);
  while (!p.finished()) p.run(1000);
  assert_true(std::abs(p.motif_extent().raw - fx::from_int(1).raw) <= 4);  // cos(pi/2) rounds to 1 ulp
  assert_true(p.progress().motifs_done >= 1);
  assert_true(c->skeleton_size() > 40);
}

// Golden pictures: small hatch renders on the builtin seashell must keep their committed
// hashes (tests/golden/hatch-*.hash), so any change to what hatching paints is seen. Regenerate
// each with (NAME ORDER: gosper 2, hilbert 3, meander 4):
//   build/bin/furrow hatch --model builtin:seashell --motif NAME --order ORDER --count 60
//     --motif-size 0.08 --size 320x200 --seed 3 -o /tmp/h.png | sed -n 's/^hash: //p'
void hatch_renders_match_golden(void**) {
  struct Case { const char* motif; int order; };
  const Case cases[] = {{"gosper", 2}, {"hilbert", 3}, {"meander", 4}};
  for (const Case& c : cases) {
    host::Session session(host::Model::load("builtin:seashell"), {320, 200}, host::default_view);
    session.render_background(2);
    LSystem l = motif(c.motif);
    HatchParams params;
    params.count = 60;
    params.order = c.order;
    params.seed = 3;
    const Box b = session.model().field().bounds();
    const fx side = fmax(fmax(b.hi.x - b.lo.x, b.hi.y - b.lo.y), b.hi.z - b.lo.z);
    params.motif_size = fx::ratio(8, 100) * side;
    params.style.min_width = fx::ratio(6, 10);
    params.style.max_width = fx::ratio(22, 10);
    const Camera& cam = session.camera();
    params.turtle.max_substep = fmax(cam.pixel_size_at(dot(b.center() - cam.eye(), cam.forward())) * 3 / 2, fx::ratio(1, 2048));
    HatchPainter p(session.canvas(), l, params);
    while (!p.finished()) p.run(1000);
    const std::string hash = host::hash_hex(host::frame_hash(session.canvas().framebuffer(), 320, 200));
    std::ifstream f(std::string(FURROW_SOURCE_DIR) + "/tests/golden/hatch-" + c.motif + ".hash");
    std::string want;
    f >> want;
    if (hash != want) fail_msg("hatch %s order %d: hash %s, committed %s", c.motif, c.order, hash.c_str(), want.c_str());
  }
}

// Each builtin motif's default look leaves the object readable: it is hatched (more than 5% of
// its pixels darkened) but not buried in ink (at most 40%), as the gallery's pictures are.
void default_looks_leave_the_object_readable(void**) {
  int wrong = 0;
  for (const char* name : {"meander", "dragon", "hilbert", "gosper", "sierpinski", "koch"}) {
    host::Session session(host::Model::load("builtin:sphere"), {320, 200}, host::default_view);
    session.render_background(2);
    const Canvas& canvas = session.canvas();
    const std::vector<uint32_t> before(canvas.framebuffer(), canvas.framebuffer() + size_t(canvas.width()) * size_t(canvas.height()));
    host::HatchOptionText text;
    text.motif = name;
    HatchParams params = host::resolve_hatch_params(text, session.model());
    host::fit_hatch_to_view(params, session.model(), session.camera());
    const LSystem l = motif(name);  // the painter keeps a reference to it
    HatchPainter p(session.canvas(), l, params);
    while (!p.finished()) p.run(4000);
    const SurfaceBuffers& surface = session.canvas().surface();
    const uint32_t* after = session.canvas().framebuffer();
    long object = 0, inked = 0;
    for (size_t i = 0; i < before.size(); ++i) {
      if (surface.depth[i] == depth_none) continue;
      ++object;
      const auto luma = [](uint32_t c) { return int((c >> 16) & 255) + int((c >> 8) & 255) + int(c & 255); };
      if (luma(after[i]) < luma(before[i]) * 3 / 4) ++inked;
    }
    const double fraction = double(inked) / double(object);
    print_message("%s: %.1f%% of the object inked\n", name, 100 * fraction);
    if (fraction <= 0.05 || fraction > 0.40) ++wrong;
  }
  assert_int_equal(wrong, 0);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(motifs_lie_on_the_surface),
      cmocka_unit_test(default_looks_leave_the_object_readable),
      cmocka_unit_test(increments_do_not_change_the_picture),
      cmocka_unit_test(budget_bounds_every_increment),
      cmocka_unit_test(increments_report_what_they_changed),
      cmocka_unit_test(seed_decides_and_repeats),
      cmocka_unit_test(cancel_stops_painting),
      cmocka_unit_test(threshold_hatches_only_the_dark),
      cmocka_unit_test(polyline_motif_is_walked),
      cmocka_unit_test(hatch_renders_match_golden),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
