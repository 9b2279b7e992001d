// The surface turtle: stays on the surface, walks the distance asked, keeps its heading
// tangent and unit, closes a square on a plane, and lifts the pen over a sharp edge; its
// sub-steps stretch only where the surface is flat, a walk split over several calls is the same
// walk, and the predicted settle stays on the surface at about one value and one gradient.
#include <cmath>
#include <vector>

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
// cmocka 1.1 declares most of its API without C linkage.
extern "C" {
#include <cmocka.h>
}

#include "device/turtle/turtle.hpp"
#include "tests/support/fixed_double.hpp"

using namespace furrow;
using furrow_test::to_d;
using furrow_test::to_fx;

namespace {

double len(const vec3& v) { return std::sqrt(to_d(v.x) * to_d(v.x) + to_d(v.y) * to_d(v.y) + to_d(v.z) * to_d(v.z)); }
double dotd(const vec3& a, const vec3& b) { return to_d(a.x) * to_d(b.x) + to_d(a.y) * to_d(b.y) + to_d(a.z) * to_d(b.z); }

// The plane y = 0 (inside below).
class Plane final : public Field {
 public:
  fx value(const vec3& p) const override { return p.y; }
  vec3 gradient(const vec3&) const override { return {fx{}, fx::from_int(1), fx{}}; }
  fx lipschitz() const override { return fx::from_int(1); }
  Box bounds() const override { return {{-4_fx, -1_fx, -4_fx}, {4_fx, 1_fx, 4_fx}}; }
};

// An axis-aligned cube of half-size a: sharp edges where the normal jumps by 90 degrees.
class Cube final : public Field {
 public:
  explicit Cube(fx a) : a_(a) {}
  fx value(const vec3& p) const override { return fmax(fmax(fabs(p.x), fabs(p.y)), fabs(p.z)) - a_; }
  fx lipschitz() const override { return fx::from_int(1); }
  Box bounds() const override { return {{-a_, -a_, -a_}, {a_, a_, a_}}; }
  fx gradient_step() const override { return fx::ratio(1, 1024); }
 private:
  fx a_;
};

struct Collect final : TurtleSink {
  std::vector<vec3> points;
  std::vector<bool> drawn;
  void moved(const vec3& p, const vec3&, bool dr) override { points.push_back(p); drawn.push_back(dr); }
};

void forward_on_a_sphere_stays_on_it_and_walks_the_distance(void**) {
  const double r = 0.8;
  const Sphere sphere({fx{}, fx{}, fx{}}, to_fx(r));
  for (int k = 0; k < 12; ++k) {
    Turtle t(sphere);
    const double a = 0.5 * k;
    assert_true(t.place({to_fx(std::cos(a)), to_fx(0.3 * std::sin(3 * a)), to_fx(std::sin(a))}, {fx{}, 1_fx, fx{}}));
    const vec3 start = t.state().position;
    const double dist = 0.2 + 0.1 * k;  // up to ~1.8 rad of arc
    Collect sink;
    assert_true(t.forward(to_fx(dist), &sink));
    for (const vec3& p : sink.points) assert_true(std::fabs(len(p) - r) < 1e-3);
    // Geodesic distance on the sphere between start and end (the walk is a great circle).
    const double cosang = dotd(start, t.state().position) / (len(start) * len(t.state().position));
    const double geo = r * std::acos(std::fmax(-1.0, std::fmin(1.0, cosang)));
    assert_true(std::fabs(geo - dist) < 0.01 * dist + 1e-3);
    // The path length equals the distance asked too.
    double walked = 0;
    vec3 prev = start;
    for (const vec3& p : sink.points) {
      walked += len(p - prev);
      prev = p;
    }
    assert_true(std::fabs(walked - dist) < 0.01 * dist + 1e-3);
  }
}

void heading_stays_tangent_and_unit(void**) {
  const Sphere sphere({fx{}, fx{}, fx{}}, 1_fx);
  Turtle t(sphere);
  assert_true(t.place({1_fx, fx::ratio(1, 5), fx{}}, {fx{}, fx{}, 1_fx}));
  for (int i = 0; i < 200; ++i) {
    t.turn(to_fx(0.37 * ((i % 7) - 3)));
    if (i % 5 == 0) t.turn_to({to_fx(std::sin(i * 0.1)), to_fx(std::cos(i * 0.3)), to_fx(0.5)});
    assert_true(t.forward(to_fx(0.05), nullptr));
    const TurtleState& s = t.state();
    assert_true(std::fabs(len(s.heading) - 1) < 1e-3);
    assert_true(std::fabs(len(s.normal) - 1) < 1e-3);
    assert_true(std::fabs(dotd(s.heading, s.normal)) < 2e-3);
  }
}

void turn_rotates_about_the_normal(void**) {
  const Plane plane;
  Turtle t(plane);
  assert_true(t.place({fx{}, fx::ratio(1, 10), fx{}}, {1_fx, fx{}, fx{}}));
  t.turn(to_fx(M_PI / 2));
  // Counter-clockwise seen from +y (outside): x turns towards -z.
  const TurtleState& s = t.state();
  assert_true(std::fabs(to_d(s.heading.x)) < 1e-4);
  assert_true(std::fabs(to_d(s.heading.z) + 1) < 1e-4);
}

void closed_square_on_a_plane_returns_to_start(void**) {
  const Plane plane;
  Turtle t(plane);
  assert_true(t.place({to_fx(0.3), to_fx(0.05), to_fx(-0.2)}, {to_fx(0.6), fx{}, to_fx(0.8)}));
  const vec3 start = t.state().position;
  for (int side = 0; side < 4; ++side) {
    assert_true(t.forward(to_fx(1.25), nullptr));
    t.turn(to_fx(M_PI / 2));
  }
  assert_true(len(t.state().position - start) < 2e-3);
  assert_true(std::fabs(to_d(t.state().position.y)) < 1e-3);
}

void line_to_reaches_the_target(void**) {
  const Sphere sphere({fx{}, fx{}, fx{}}, 1_fx);
  Turtle t(sphere);
  assert_true(t.place({1_fx, fx{}, fx{}}, {fx{}, 1_fx, fx{}}));
  const vec3 target{fx{}, to_fx(0.6), to_fx(0.8)};
  Collect sink;
  assert_true(t.line_to(target, &sink));
  assert_true(len(t.state().position - target) < 0.02);
  for (const vec3& p : sink.points) assert_true(std::fabs(len(p) - 1) < 1e-3);
}

void sharp_edge_lifts_the_pen(void**) {
  const Cube cube(fx::ratio(1, 2));
  Turtle t(cube);
  // On the top face, heading to +x, walk over the edge at x = 0.5 and down the side.
  assert_true(t.place({fx{}, to_fx(0.52), fx{}}, {1_fx, fx{}, fx{}}));
  Collect sink;
  assert_true(t.forward(to_fx(0.9), &sink));
  int drawn = 0, lifted = 0;
  for (bool dr : sink.drawn) (dr ? drawn : lifted)++;
  assert_true(lifted >= 1);
  assert_true(drawn > lifted);
  // It went over the edge: ends on the side face below the top.
  assert_true(to_d(t.state().position.y) < 0.45);
  assert_true(std::fabs(to_d(t.state().position.x) - 0.5) < 0.01);
  // Pen up: nothing is drawn at all.
  Turtle u(cube);
  assert_true(u.place({fx{}, to_fx(0.52), fx{}}, {1_fx, fx{}, fx{}}));
  u.pen(false);
  Collect none;
  assert_true(u.forward(to_fx(0.3), &none));
  for (bool dr : none.drawn) assert_false(dr);
}

struct CollectNormals final : TurtleSink {
  std::vector<vec3> points, normals;
  void moved(const vec3& p, const vec3& n, bool) override { points.push_back(p); normals.push_back(n); }
};

void substeps_stretch_only_where_flat(void**) {
  TurtleParams params;
  params.max_substep = fx::ratio(1, 64);
  params.flat_stretch = 4;
  // A plane: after the first sub-step (shape unknown) every one is four base sub-steps long.
  const Plane plane;
  Turtle t(plane, params);
  assert_true(t.place({fx{}, fx::ratio(1, 10), fx{}}, {1_fx, fx{}, fx{}}));
  assert_true(t.forward(1_fx, nullptr));
  assert_true(t.steps() >= 16 && t.steps() <= 18);
  assert_true(std::fabs(to_d(t.state().position.x) - 1.0) < 1e-3);
  // Spheres: a sub-step longer than the base one never turns the normal by much more than
  // flat_turn, and on a small sphere (the normal turns by 0.3 per base sub-step) none is longer.
  for (const double r : {0.05, 0.3, 1.0}) {
    const Sphere sphere({fx{}, fx{}, fx{}}, to_fx(r));
    Turtle u(sphere, params);
    assert_true(u.place({to_fx(r), to_fx(0.2 * r), fx{}}, {fx{}, 1_fx, to_fx(0.3)}));
    CollectNormals sink;
    vec3 prev_p = u.state().position, prev_n = u.state().normal;
    for (int i = 0; i < 40; ++i) {
      assert_true(u.forward(to_fx(0.05), &sink));
      u.turn(to_fx(0.4 * ((i % 5) - 2)));
    }
    int long_steps = 0;
    for (size_t i = 0; i < sink.points.size(); ++i) {
      const double chord = len(sink.points[i] - prev_p), turned = len(sink.normals[i] - prev_n);
      if (chord > to_d(params.max_substep) * 1.02) {
        ++long_steps;
        assert_true(turned <= 2 * to_d(params.flat_turn) + 2e-3);
      }
      prev_p = sink.points[i];
      prev_n = sink.normals[i];
    }
    if (r < 0.1) assert_int_equal(long_steps, 0);
    if (r > 0.9) assert_true(long_steps > int(sink.points.size()) / 2);
  }
}

void a_walk_split_over_calls_is_the_same_walk(void**) {
  const Field* shell = builtin_model("seashell");
  TurtleParams params;
  params.max_substep = fx::ratio(1, 256);
  Turtle a(*shell, params), b(*shell, params);
  const vec3 start = shell->bounds().hi;
  assert_true(a.place(start, {fx{}, 1_fx, fx{}}));
  assert_true(b.place(start, {fx{}, 1_fx, fx{}}));
  CollectNormals sa, sb;
  for (int i = 0; i < 30; ++i) {
    const fx turn = to_fx(0.3 * ((i % 7) - 3));
    a.turn(turn);
    b.turn(turn);
    assert_true(a.forward(to_fx(0.04), &sa));
    fx left = to_fx(0.04);
    while (left.raw > 0) assert_true(b.forward_some(left, 1 + i % 3, &sb));
  }
  assert_int_equal(sa.points.size(), sb.points.size());
  for (size_t i = 0; i < sa.points.size(); ++i) {
    assert_true(sa.points[i] == sb.points[i]);
    assert_true(sa.normals[i] == sb.normals[i]);
  }
}

void predicted_settle_stays_on_the_surface_cheaply(void**) {
  // The noisy seashell and the CSG object (creases where its pieces meet): every point reached
  // is within the locator's tolerance of the surface (|f| <= tolerance * L); on the shell most
  // sub-steps cost one or two values and one gradient.
  TurtleParams params;
  params.max_substep = fx::ratio(1, 256);
  for (const char* name : {"csg", "seashell"}) {
    const Field* field = builtin_model(name);
    Turtle c(*field, params);
    assert_true(c.place(field->bounds().hi, {fx{}, 1_fx, fx{}}));
    CollectNormals points;
    uint32_t seed = 7;
    for (int i = 0; i < 400; ++i) {
      seed = seed * 1664525u + 1013904223u;
      c.turn(fx::from_raw(int32_t(seed >> 14) - (1 << 17)));
      if (!c.forward(fx::ratio(1, 32), &points)) assert_true(c.place(field->bounds().hi, {fx{}, 1_fx, fx{}}));
    }
    const double tol = to_d(params.locator.tolerance) * to_d(field->lipschitz());
    for (const vec3& p : points.points) assert_true(std::fabs(to_d(field->value(p))) <= tol + 1.0 / 65536);
  }
  const Field* shell = builtin_model("seashell");
  Turtle t(*shell, params);
  assert_true(t.place(shell->bounds().hi, {fx{}, 1_fx, fx{}}));
  CollectNormals sink;
  uint32_t rng = 99;
  int restarts = 0;
  for (int i = 0; i < 400; ++i) {
    rng = rng * 1664525u + 1013904223u;
    t.turn(fx::from_raw(int32_t(rng >> 14) - (1 << 17)));
    if (!t.forward(fx::ratio(1, 64), &sink)) {
      ++restarts;
      assert_true(t.place(shell->bounds().hi, {fx{}, 1_fx, fx{}}));
    }
  }
  assert_true(restarts <= 2);
  const double tol = to_d(params.locator.tolerance) * to_d(shell->lipschitz());
  double worst = 0;
  for (const vec3& p : sink.points) worst = std::fmax(worst, std::fabs(to_d(shell->value(p))));
  assert_true(worst <= tol + 1.0 / 65536);
  const TurtleCounters& k = t.counters();
  const double steps = double(t.steps());
  assert_true(steps > 400);
  assert_true(double(k.values) <= 1.6 * steps);
  assert_true(double(k.gradients) <= 1.2 * steps);
  assert_true(double(k.locator) <= 0.1 * steps);
  // On a sphere the prediction is all it takes.
  const Sphere sphere({fx{}, fx{}, fx{}}, to_fx(0.7));
  Turtle u(sphere, params);
  assert_true(u.place({1_fx, fx{}, fx{}}, {fx{}, 1_fx, fx{}}));
  for (int i = 0; i < 100; ++i) {
    u.turn(to_fx(0.5));
    assert_true(u.forward(fx::ratio(1, 32), nullptr));
  }
  assert_true(u.counters().values <= uint64_t(u.steps()) + 2);
  assert_int_equal(u.counters().locator, 0);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(forward_on_a_sphere_stays_on_it_and_walks_the_distance),
      cmocka_unit_test(heading_stays_tangent_and_unit),
      cmocka_unit_test(turn_rotates_about_the_normal),
      cmocka_unit_test(closed_square_on_a_plane_returns_to_start),
      cmocka_unit_test(line_to_reaches_the_target),
      cmocka_unit_test(sharp_edge_lifts_the_pen),
      cmocka_unit_test(substeps_stretch_only_where_flat),
      cmocka_unit_test(a_walk_split_over_calls_is_the_same_walk),
      cmocka_unit_test(predicted_settle_stays_on_the_surface_cheaply),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
