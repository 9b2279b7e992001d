// Turtle sub-steps per second on analytic objects and on a 128^3 voxel grid, with a
// double-precision turtle on the sphere (same floating step: tangent move, Newton settle,
// heading carried) as the reference in the same run.
//
//   build/bin/bench_turtle [STEPS]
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

// A random walk: forward in pieces of 8 sub-steps, turning between pieces.
double fixed_walk(const Field& field, int steps) {
  TurtleParams params;
  params.max_substep = fx::ratio(1, 128);
  Turtle t(field, params);
  const Box b = field.bounds();
  t.place(b.hi, {fx{}, fx::from_int(1), fx{}});
  uint32_t rng = 12345;
  const auto t0 = Clock::now();
  int lost = 0;
  while (t.steps() < steps) {
    rng = rng * 1664525u + 1013904223u;
    t.turn(fx::from_raw(int32_t(rng >> 14) - (1 << 17)));  // +-2 rad
    if (!t.forward(params.max_substep * 8, nullptr)) {
      ++lost;
      t.place(b.hi, {fx{}, fx::from_int(1), fx{}});
    }
  }
  const double s = seconds_since(t0);
  if (lost) std::fprintf(stderr, "  (%d restarts)\n", lost);
  return t.steps() / s;
}

struct V { double x, y, z; };
V operator+(V a, V b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V operator-(V a, V b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V operator*(V a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dotv(V a, V b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V crossv(V a, V b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V unit(V a) { return a * (1.0 / std::sqrt(dotv(a, a))); }

// The same algorithm in double on the unit sphere (field |p| - 1, gradient p/|p|).
double double_walk(int steps) {
  V p{1, 0, 0}, n{1, 0, 0}, h{0, 1, 0};
  const double sub = 1.0 / 128;
  uint32_t rng = 12345;
  int done = 0;
  const auto t0 = Clock::now();
  while (done < steps) {
    rng = rng * 1664525u + 1013904223u;
    const double a = (double(int32_t(rng >> 14) - (1 << 17))) / 65536.0;
    h = unit(h * std::cos(a) + crossv(n, h) * std::sin(a));
    for (int i = 0; i < 8; ++i, ++done) {
      V q = p + h * sub;
      for (int k = 0; k < 4; ++k) {  // Newton along the gradient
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
  return done / s;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 200000;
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

  std::vector<double> r_sphere, r_shell, r_grid, r_double;
  for (int rep = 0; rep < 5; ++rep) {
    r_sphere.push_back(fixed_walk(*sphere, steps));
    r_double.push_back(double_walk(steps));
    r_shell.push_back(fixed_walk(*seashell, steps));
    r_grid.push_back(fixed_walk(grid, steps));
  }
  std::printf("turtle sub-steps per second, median of 5 runs of %d steps (one thread):\n", steps);
  std::printf("  sphere, fixed point      %10.0f\n", median(r_sphere));
  std::printf("  sphere, double reference %10.0f   (fixed/double %.2f)\n", median(r_double), median(r_sphere) / median(r_double));
  std::printf("  seashell, analytic       %10.0f\n", median(r_shell));
  std::printf("  seashell, 128^3 voxels   %10.0f   (voxel/analytic %.2f)\n", median(r_grid), median(r_grid) / median(r_shell));
  return 0;
}
