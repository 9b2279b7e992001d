// The locator: from points near a surface it settles onto it (|f| within tolerance) in a bounded
// number of iterations, lands on the closest surface point of a sphere and a torus (checked
// against the double-precision answer), returns a unit normal matching the analytic one, and
// fails cleanly (ok = false, no hang) where there is nothing sensible to find.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

extern "C" {
#include <cmocka.h>
}

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "device/volume/volume.hpp"
#include "tests/support/splitmix64.hpp"
#include "tests/support/volume_reference.hpp"

using namespace furrow;
using furrow_test::SplitMix64;
using reference::D3;
using reference::len;
using reference::to_d;
using reference::to_fx;
using reference::unit;

namespace {

// A uniformly distributed unit vector (rejection sampling in the unit ball).
D3 random_direction(SplitMix64& rng) {
  while (true) {
    const D3 d{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const double l = len(d);
    if (l > 0.1 && l <= 1) return d * (1 / l);
  }
}

const LocatorParams defaults{};
double tolerance_value(const Field& f) { return to_d(defaults.tolerance) * to_d(f.lipschitz()) + 1.0 / 65536; }

void check_unit(const vec3& n) { assert_true(std::fabs(len(to_d(n)) - 1.0) < 1e-3); }

// The worst the locator does against an analytic answer over many starting points.
struct Worst {
  double point = 0, normal = 0;
  int iterations = 0;

  // Locates from `start` and compares with truth(s, closest, normal): the closest point and
  // the normal there for the start s as the core sees it.
  template <typename Truth>
  void locate_from(const Field& f, D3 start, Truth&& truth) {
    const Located at = locate(f, to_fx(start));
    assert_true(at.ok);
    assert_true(std::fabs(to_d(f.value(at.point))) <= tolerance_value(f));
    D3 closest{}, n{};
    truth(to_d(to_fx(start)), closest, n);
    point = std::max(point, len(to_d(at.point) - closest));
    normal = std::max(normal, len(to_d(at.normal) - n));
    check_unit(at.normal);
    iterations = std::max(iterations, at.iterations);
  }
  void expect_within(double max_point, double max_normal, int max_iterations) const {
    assert_true(point <= max_point);
    assert_true(normal <= max_normal);
    assert_true(iterations <= max_iterations);
  }
  void print(const char* name) const {
    std::printf("%s: closest point within %.2e, normal within %.2e, at most %d iterations\n", name, point, normal,
                iterations);
  }
};

// From 5000 starting points start(rng): the locator's worst against truth (as locate_from).
template <typename Start, typename Truth>
Worst worst_of_5000(const char* name, const Field& f, uint64_t seed, Start&& start, Truth&& truth) {
  SplitMix64 rng{seed};
  Worst worst;
  for (int n = 0; n < 5000; ++n) worst.locate_from(f, start(rng), truth);
  worst.print(name);
  return worst;
}

void test_sphere_closest_point(void**) {
  const D3 c{0.1, -0.05, 0.2};
  const double r = 0.7;
  const Sphere sphere(to_fx(c), to_fx(r));
  const Worst worst = worst_of_5000(
      "sphere", sphere, 1,
      [&](SplitMix64& rng) {
        const D3 dir = random_direction(rng);
        return c + dir * (r + rng.uniform(-0.4, 0.4));
      },
      [&](D3 s, D3& closest, D3& normal) {
        normal = unit(s - c);
        closest = c + normal * r;
      });
  // 0.4 away with steps of 1/8: four clamped steps, then Newton converges in one or two.
  worst.expect_within(2e-4, 1e-3, 8);
}

void test_torus_closest_point(void**) {
  const double R = 0.62, r = 0.26;
  const Torus torus({}, to_fx(R), to_fx(r));
  const Worst worst = worst_of_5000(
      "torus", torus, 2,
      [&](SplitMix64& rng) {
        // A point at distance d from the tube's core circle, d in (0.1, 0.4).
        const double a = rng.uniform(0, 2 * reference::kPi), b = rng.uniform(0, 2 * reference::kPi);
        const double d = rng.uniform(0.1, 0.4);
        return D3{(R + d * std::cos(b)) * std::cos(a), d * std::sin(b), (R + d * std::cos(b)) * std::sin(a)};
      },
      [&](D3 s, D3& closest, D3& normal) {
        const double ring = std::hypot(s.x, s.z);
        const D3 core{s.x / ring * R, 0, s.z / ring * R};
        normal = unit(s - core);
        closest = core + normal * r;
      });
  worst.expect_within(3e-4, 2e-3, 8);
}

// Points within 0.05 of the seashell's surface: found by bisection between a point inside and
// one outside, then pushed off it in a random direction.
void test_seashell_settles(void**) {
  const Field& shell = *builtin_model("seashell");
  SplitMix64 rng{3};
  int tried = 0, ok = 0, worst_iterations = 0;
  double worst_move = 0;
  while (tried < 3000) {
    const D3 a{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const D3 b{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const bool a_in = shell.value(to_fx(a)).raw < 0;
    if (a_in == (shell.value(to_fx(b)).raw < 0)) continue;
    D3 lo = a, hi = b;
    for (int i = 0; i < 30; ++i) {
      const D3 m = (lo + hi) * 0.5;
      if ((shell.value(to_fx(m)).raw < 0) == a_in) lo = m; else hi = m;
    }
    const D3 start = lo + random_direction(rng) * rng.uniform(0, 0.05);
    ++tried;
    const Located at = locate(shell, to_fx(start));
    if (!at.ok) continue;
    ++ok;
    assert_true(std::fabs(to_d(shell.value(at.point))) <= tolerance_value(shell));
    check_unit(at.normal);
    // The normal is the field's gradient direction there.
    assert_true(len(to_d(at.normal) - unit(to_d(shell.gradient(at.point)))) < 1e-3);
    worst_move = std::max(worst_move, len(to_d(at.point) - to_d(to_fx(start))));
    worst_iterations = std::max(worst_iterations, at.iterations);
  }
  std::printf("seashell: %d of %d settled, farthest move %.3f, at most %d iterations\n", ok, tried, worst_move,
              worst_iterations);
  assert_true(ok >= tried * 995 / 1000);
  assert_true(worst_iterations <= defaults.max_iterations);
  // Starting within 0.05 of the surface, the point found is near where it started.
  assert_true(worst_move <= 0.15);
}

void test_other_models_settle(void**) {
  VoxelGrid grid(33, 33, 33, {to_fx(-1.0), to_fx(-1.0), to_fx(-1.0)}, fx::ratio(1, 16), fx{});
  for (uint32_t k = 0; k < 33; ++k)
    for (uint32_t j = 0; j < 33; ++j)
      for (uint32_t i = 0; i < 33; ++i) grid.at(i, j, k) = to_fx(len(D3{-1.0 + i / 16.0, -1.0 + j / 16.0, -1.0 + k / 16.0}) - 0.6);
  grid.update_lipschitz();
  const Field* fields[] = {builtin_model("csg"), builtin_model("torus"), &grid};
  for (const Field* f : fields) {
    SplitMix64 rng{4};
    int ok = 0, tried = 0;
    for (int n = 0; n < 2000; ++n) {
      const D3 p{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
      const double v = to_d(f->value(to_fx(p)));
      if (std::fabs(v) > 0.1) continue;
      ++tried;
      const Located at = locate(*f, to_fx(p));
      if (!at.ok) continue;
      ++ok;
      assert_true(std::fabs(to_d(f->value(at.point))) <= tolerance_value(*f));
      check_unit(at.normal);
    }
    assert_true(tried > 100);
    assert_true(ok >= tried * 99 / 100);
  }
}

void test_clean_failures(void**) {
  const Sphere sphere({}, to_fx(0.5));
  // The centre: zero gradient, no direction to move in.
  const Located centre = locate(sphere, {});
  assert_false(centre.ok);
  // Just off the centre the direction exists again: it moves out to the surface.
  const Located near_centre = locate(sphere, to_fx(D3{0.01, 0, 0}));
  assert_true(near_centre.ok);
  assert_true(std::fabs(to_d(near_centre.point.x) - 0.5) < 1e-3);
  // Far away: steps are clamped, iterations bounded, failure reported.
  LocatorParams p;
  const Located far = locate(sphere, to_fx(D3{20, 0, 0}), p);
  assert_false(far.ok);
  assert_true(far.iterations <= p.max_iterations);
  // Saturated coordinates do not hang or overflow.
  const Located huge = locate(sphere, {fx::max(), fx::min(), fx::max()});
  assert_false(huge.ok);
  // With no iterations allowed only a point already on the surface is accepted.
  LocatorParams none;
  none.max_iterations = 0;
  assert_false(locate(sphere, to_fx(D3{0.6, 0, 0}), none).ok);
  assert_true(locate(sphere, to_fx(D3{0.5, 0, 0}), none).ok);
  // Nonsense parameters fall back to sane ones instead of looping.
  LocatorParams odd;
  odd.max_step = fx{};
  odd.tolerance = fx::from_raw(-5);
  const Located fixed = locate(sphere, to_fx(D3{0.3, 0.2, 0.1}), odd);
  assert_true(fixed.ok);
  assert_true(std::fabs(to_d(sphere.value(fixed.point))) <= 2.0 / 65536);
  // A field that is flat everywhere: nothing to find.
  struct Flat final : Field {
    fx value(const vec3&) const override { return fx::ratio(1, 4); }
    fx lipschitz() const override { return fx::from_int(1); }
    Box bounds() const override { return {}; }
  } flat;
  assert_false(locate(flat, {}).ok);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_sphere_closest_point),
      cmocka_unit_test(test_torus_closest_point),
      cmocka_unit_test(test_seashell_settles),
      cmocka_unit_test(test_other_models_settle),
      cmocka_unit_test(test_clean_failures),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
