// Shading normals of voxel grids: VoxelGrid::shading_gradient blends the nodes' central
// differences, so it reproduces a linear field's gradient exactly, is continuous across cell
// faces (where the trilinear interpolant's own gradient jumps), and on the paper's scanned head
// turns smoothly along a path over the surface while still pointing where gradient() points.
#include <cstdint>
#include <string>

#include "device/volume/volume.hpp"
#include "scan/scan.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow;

namespace {

// f(p) = a . p + b sampled on a grid (values small enough that nothing saturates).
VoxelGrid linear_grid(vec3 a, fx b, uint32_t n) {
  VoxelGrid g(n, n + 1, n + 2, vec3{fx::ratio(-1, 2), fx::ratio(-1, 2), fx::ratio(-1, 2)}, fx::ratio(1, 16), fx{});
  for (uint32_t k = 0; k < g.nz(); ++k)
    for (uint32_t j = 0; j < g.ny(); ++j)
      for (uint32_t i = 0; i < g.nx(); ++i) {
        const vec3 p = g.origin() + vec3{g.cell() * int32_t(i), g.cell() * int32_t(j), g.cell() * int32_t(k)};
        g.at(i, j, k) = dot(a, p) + b;
      }
  g.update_lipschitz();
  return g;
}

fx max_abs_diff(const vec3& u, const vec3& v) { return fmax(fmax(fabs(u.x - v.x), fabs(u.y - v.y)), fabs(u.z - v.z)); }

// Angle between unit vectors as 1 - cos (exact enough to compare against small bounds).
fx one_minus_cos(const vec3& u, const vec3& v) { return fx::from_int(1) - dot(normalize(u), normalize(v)); }

void linear_field_gradient_is_exact(void**) {
  const vec3 a{fx::ratio(3, 10), fx::ratio(-7, 10), fx::ratio(1, 2)};
  const VoxelGrid g = linear_grid(a, fx::ratio(1, 10), 12);
  const Box b = g.bounds();
  // Points all over the grid, faces and corners included (one-sided differences there).
  for (int s = 0; s <= 40; ++s)
    for (int t = 0; t <= 40; t += 5) {
      const vec3 p{b.lo.x + (b.hi.x - b.lo.x) * fx::ratio(s, 40), b.lo.y + (b.hi.y - b.lo.y) * fx::ratio(t, 40),
                   b.lo.z + (b.hi.z - b.lo.z) * fx::ratio((s * 7 + t) % 41, 40)};
      // Sample rounding is at most half a raw unit per node; over two cells of 1/16 that is
      // 8 raw units of gradient, and the blends add a few more.
      assert_true(max_abs_diff(g.shading_gradient(p), a).raw <= 24);
      assert_true(max_abs_diff(g.gradient(p), a).raw <= 24);
    }
}

void continuous_across_cell_faces(void**) {
  // A curved field (a ball's squared distance), where the trilinear gradient jumps at faces.
  VoxelGrid g(17, 17, 17, vec3{fx::from_int(-1), fx::from_int(-1), fx::from_int(-1)}, fx::ratio(1, 8), fx{});
  for (uint32_t k = 0; k < 17; ++k)
    for (uint32_t j = 0; j < 17; ++j)
      for (uint32_t i = 0; i < 17; ++i) {
        const vec3 p = g.origin() + vec3{g.cell() * int32_t(i), g.cell() * int32_t(j), g.cell() * int32_t(k)};
        g.at(i, j, k) = dot(p, p) - fx::ratio(1, 2);
      }
  g.update_lipschitz();
  // On both sides of the face x = 1/4 (a node plane), a hair apart.
  fx exact_jump{}, shading_jump{};
  for (int s = -6; s <= 6; ++s) {
    const fx y = fx::ratio(s, 13), z = fx::ratio(3 - s, 11);
    const vec3 left{fx::ratio(1, 4) - fx::from_raw(2), y, z}, right{fx::ratio(1, 4) + fx::from_raw(2), y, z};
    exact_jump = fmax(exact_jump, max_abs_diff(g.gradient(left), g.gradient(right)));
    shading_jump = fmax(shading_jump, max_abs_diff(g.shading_gradient(left), g.shading_gradient(right)));
  }
  assert_true(shading_jump.raw <= 16);             // continuous: only rounding differs
  assert_true(exact_jump > fx::ratio(1, 100));     // the interpolant's gradient does jump
}

void head_normals_turn_smoothly(void**) {
  scan::BuildOptions options;
  options.holes = scan::BuildOptions::Holes::close;  // builtin:head, as the kiosk shows it
  options.resolution = 64;
  VoxelGrid head;
  std::string error;
  assert_true(scan::build_volume_from_file(std::string(FURROW_SHARED_DATA) + "/models/head.off", options, head, nullptr,
                                           {}, error));
  // A path across the head through its centre, settled onto the surface by bisection on each
  // ray from the centre: consecutive points are 1/32 of a cell apart along the path.
  const Box b = head.bounds();
  const vec3 c = b.center();
  const fx cell = head.cell();
  fx worst_exact{}, worst_shading{}, worst_disagreement{};
  vec3 prev_exact{}, prev_shading{};
  int points = 0;
  for (int k = -320; k <= 320; ++k) {
    const vec3 dir = normalize(vec3{fx::from_int(1), cell * k / 32, fx::ratio(1, 3)});
    fx lo{}, hi = fx::from_int(2);
    if (head.value(c + dir * hi).raw <= 0) continue;
    for (int i = 0; i < 30; ++i) {
      const fx m = (lo + hi) / 2;
      (head.value(c + dir * m).raw <= 0 ? lo : hi) = m;
    }
    const vec3 p = c + dir * lo;
    const vec3 e = head.gradient(p), s = head.shading_gradient(p);
    if (points > 0) {
      worst_exact = fmax(worst_exact, one_minus_cos(e, prev_exact));
      worst_shading = fmax(worst_shading, one_minus_cos(s, prev_shading));
    }
    worst_disagreement = fmax(worst_disagreement, one_minus_cos(e, s));
    prev_exact = e;
    prev_shading = s;
    ++points;
  }
  assert_true(points > 400);
  // 1 - cos of 1 degree is 0.000152, of 8 degrees 0.00973: the shading normal turns by less
  // than a degree between neighbours 1/32 of a cell apart (the exact gradient by several at
  // cell faces) and stays within 8 degrees of the exact gradient.
  assert_true(worst_shading < fx::ratio(152, 1000000));
  assert_true(worst_shading * 4 < worst_exact);
  assert_true(worst_disagreement < fx::ratio(973, 100000));
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(linear_field_gradient_is_exact),
      cmocka_unit_test(continuous_across_cell_faces),
      cmocka_unit_test(head_normals_turn_smoothly),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
