// The surface turtle against the algorithm it replaced, in the same run, on analytic objects and
// on a 128^3 voxel grid; and a double-precision turtle on the sphere as a floating-point
// reference (same floating step: tangent move, Newton settle, heading carried).
//
// "Previous": a sub-step of max_substep every time, settled by the full locator (a value and a
// gradient per Newton step, a gradient for the normal), with a rescaled retry when the chord is
// off by more than 1/64. "Current": the Turtle (longer sub-steps where the surface is flat,
// predicted settle along the previous gradient). Both walk the same random walk: pieces of four
// base sub-steps with a random turn of up to +-2 rad between them. Since the two take sub-steps
// of different lengths, speed is given as distance walked per second, in base sub-steps.
//
//   build-*/bin/bench_turtle [PIECES]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "device/turtle/turtle.hpp"

using namespace furrow;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

const fx base_step = fx::ratio(1, 256);  // about 1.5 px of the Figure 4 picture (1920x1080)
constexpr int substeps_per_piece = 4;

// Counts what the walk asks of the field.
class Counting final : public Field {
 public:
  explicit Counting(const Field& f) : f_(f) {}
  fx value(const vec3& p) const override { ++values; return f_.value(p); }
  vec3 gradient(const vec3& p) const override { ++gradients; return f_.gradient(p); }
  fx lipschitz() const override { return f_.lipschitz(); }
  Box bounds() const override { return f_.bounds(); }
  fx gradient_step() const override { return f_.gradient_step(); }
  mutable uint64_t values = 0, gradients = 0;
 private:
  const Field& f_;
};

// The previous turtle's walk (its forward(): fixed sub-steps, the full locator each).
class PreviousTurtle {
 public:
  PreviousTurtle(const Field& f, fx step) : f_(f), step_(step) {}
  bool place(const vec3& near, const vec3& hint) {
    const Located at = locate(f_, near);
    if (!at.ok) return false;
    p_ = at.point; n_ = at.normal;
    h_ = normalize(hint - n_ * dot(hint, n_));
    return true;
  }
  void turn(fx radians) {
    fx s, c;
    sincos(radians, s, c);
    const vec3 side = cross(n_, h_);
    const vec3 t = h_ * c + side * s;
    h_ = normalize(t - n_ * dot(t, n_));
  }
  bool forward(fx distance) {
    for (fx left = distance; left.raw > 0;) {
      const fx len = fmin(left, step_);
      Located at = locate(f_, p_ + h_ * len);
      if (!at.ok) return false;
      const vec3 chord = at.point - p_;
      const fx c = length(chord);
      if (c.raw > 0 && fabs(c - len) > len / 64) {
        const Located again = locate(f_, p_ + chord * (len / c));
        if (again.ok) at = again;
      }
      vec3 h = normalize(h_ - at.normal * dot(h_, at.normal));
      p_ = at.point; n_ = at.normal;
      if (!(h == vec3{})) h_ = h;
      left -= len;
      ++steps;
    }
    return true;
  }
  uint64_t steps = 0;
 private:
  const Field& f_;
  fx step_;
  vec3 p_{}, n_{}, h_{};
};

struct Result {
  double distance_per_s;  // in base sub-steps per second
  double substeps_per_piece, values_per_piece, gradients_per_piece, locator_share, shortened_share, rescaled_share;
};

template <class Walker>
Result walk(Walker& t, const Counting& field, int pieces, uint64_t (*steps)(const Walker&)) {
  const Box b = field.bounds();
  const vec3 start = b.hi;
  const vec3 hint{fx{}, fx::from_int(1), fx{}};
  t.place(start, hint);
  uint32_t rng = 12345;
  int lost = 0;
  const uint64_t v0 = field.values, g0 = field.gradients, s0 = steps(t);
  const auto t0 = Clock::now();
  for (int i = 0; i < pieces; ++i) {
    rng = rng * 1664525u + 1013904223u;
    t.turn(fx::from_raw(int32_t(rng >> 14) - (1 << 17)));  // +-2 rad
    if (!t.forward(base_step * substeps_per_piece)) {
      ++lost;
      t.place(start, hint);
    }
  }
  const double s = seconds_since(t0);
  if (lost) std::fprintf(stderr, "  (%d restarts)\n", lost);
  Result r{};
  r.distance_per_s = double(pieces) * substeps_per_piece / s;
  r.substeps_per_piece = double(steps(t) - s0) / pieces;
  r.values_per_piece = double(field.values - v0) / pieces;
  r.gradients_per_piece = double(field.gradients - g0) / pieces;
  return r;
}

struct CurrentWalker {
  Turtle t;
  bool place(const vec3& p, const vec3& h) { return t.place(p, h); }
  void turn(fx a) { t.turn(a); }
  bool forward(fx d) { return t.forward(d, nullptr); }
};

struct V { double x, y, z; };
V operator+(V a, V b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V operator-(V a, V b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V operator*(V a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dotv(V a, V b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V crossv(V a, V b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V unit(V a) { return a * (1.0 / std::sqrt(dotv(a, a))); }

// The previous algorithm in double on the unit sphere (field |p| - 1, gradient p/|p|).
double double_walk(int pieces) {
  V p{1, 0, 0}, n{1, 0, 0}, h{0, 1, 0};
  const double sub = 1.0 / 256;
  uint32_t rng = 12345;
  const auto t0 = Clock::now();
  for (int i = 0; i < pieces; ++i) {
    rng = rng * 1664525u + 1013904223u;
    const double a = (double(int32_t(rng >> 14) - (1 << 17))) / 65536.0;
    h = unit(h * std::cos(a) + crossv(n, h) * std::sin(a));
    for (int k = 0; k < substeps_per_piece; ++k) {
      V q = p + h * sub;
      for (int it = 0; it < 4; ++it) {  // Newton along the gradient
        const double len = std::sqrt(dotv(q, q));
        const double f = len - 1;
        if (std::fabs(f) < 1e-9) break;
        q = q - q * (f / len);
      }
      n = unit(q);
      h = unit(h - n * dotv(h, n));
      p = q;
    }
  }
  const double s = seconds_since(t0);
  if (std::fabs(std::sqrt(dotv(p, p)) - 1) > 1e-6) std::fprintf(stderr, "double walk drifted\n");
  return double(pieces) * substeps_per_piece / s;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void compare(const char* name, const Field& f, int pieces, double double_rate = 0) {
  std::vector<double> prev_rate, cur_rate;
  Result prev{}, cur{};
  Counting counted(f);
  for (int rep = 0; rep < 5; ++rep) {
    PreviousTurtle p(counted, base_step);
    prev = walk(p, counted, pieces, +[](const PreviousTurtle& w) { return w.steps; });
    prev_rate.push_back(prev.distance_per_s);
    TurtleParams params;
    params.max_substep = base_step;
    CurrentWalker c{Turtle(counted, params)};
    cur = walk(c, counted, pieces, +[](const CurrentWalker& w) { return uint64_t(w.t.steps()); });
    const TurtleCounters& k = c.t.counters();
    cur.locator_share = double(k.locator) / double(c.t.steps());
    cur.shortened_share = double(k.shortened) / double(c.t.steps());
    cur.rescaled_share = double(k.rescaled) / double(c.t.steps());
    cur_rate.push_back(cur.distance_per_s);
  }
  std::printf("%-22s previous %10.0f  current %10.0f  current/previous %.2f", name, median(prev_rate), median(cur_rate),
              median(cur_rate) / median(prev_rate));
  if (double_rate > 0) std::printf("  (double, previous algorithm: %.0f)", double_rate);
  std::printf("\n%-22s per piece of %d base sub-steps: previous %.2f sub-steps, %.2f values, %.2f gradients; "
              "current %.2f sub-steps, %.2f values, %.2f gradients (%.1f%% to the locator, %.1f%% rescaled, %.1f%% walked again shorter)\n",
              "", substeps_per_piece, prev.substeps_per_piece, prev.values_per_piece, prev.gradients_per_piece,
              cur.substeps_per_piece, cur.values_per_piece, cur.gradients_per_piece, 100 * cur.locator_share,
              100 * cur.rescaled_share, 100 * cur.shortened_share);
}

}  // namespace

int main(int argc, char** argv) {
  const int pieces = argc > 1 ? std::atoi(argv[1]) : 50000;
  const Field* sphere = builtin_model("sphere");
  const Field* seashell = builtin_model("seashell");
  // The seashell sampled on 128^3 nodes over its box, as a scan's volume would be.
  const Box b = seashell->bounds();
  const fx side = fmax(fmax(b.hi.x - b.lo.x, b.hi.y - b.lo.y), b.hi.z - b.lo.z);
  const fx cell = side / 127;
  VoxelGrid grid(128, 128, 128, b.lo, cell, fx{});
  for (uint32_t k = 0; k < 128; ++k)
    for (uint32_t j = 0; j < 128; ++j)
      for (uint32_t i = 0; i < 128; ++i)
        grid.at(i, j, k) = seashell->value(b.lo + vec3{cell * int32_t(i), cell * int32_t(j), cell * int32_t(k)});
  grid.update_lipschitz();

  std::printf("distance walked per second, in base sub-steps of 1/256, median of 5 runs of %d pieces (one thread):\n",
              pieces);
  std::vector<double> d;
  for (int rep = 0; rep < 5; ++rep) d.push_back(double_walk(pieces));
  compare("sphere", *sphere, pieces, median(d));
  compare("seashell, analytic", *seashell, pieces);
  compare("seashell, 128^3 voxels", grid, pieces);
  return 0;
}
