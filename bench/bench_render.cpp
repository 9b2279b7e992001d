// Full-frame background rendering (ray march + shade): the accelerated renderer on two threads
// and on one, against the naive per-pixel reference march on one thread, in the same run.
//
//   build/bin/bench_render [--size WxH]... [--model NAME]... [--repeat N] [--naive-repeat N]
//                          [--png DIR] [--pitch DEG] [--yaw DEG] [--ortho]
//
// Without --size it runs 1280x800 and 1920x1080; without --model, every model. --png writes
// each accelerated frame's background as DIR/render_MODEL_WxH.png.

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "device/render/render.hpp"
#include "host/png.hpp"

using namespace furrow;
using Clock = std::chrono::steady_clock;

namespace {

struct Model {
  std::string name;
  const Field* field;
};

std::vector<Model> all_models() {
  std::vector<Model> out;
  for (const char* const* n = builtin_model_names(); *n; ++n) out.push_back({*n, builtin_model(*n)});
  return out;
}

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// CPU time of the calling thread: on a machine shared with other work it still shows what the
// render itself costs.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0 : (n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2);
}

// Bands of render_band_rows handed to whichever thread is free, as the program's background
// job does (a core the machine slows down then takes fewer bands).
// `antialias` runs the edge pass instead (the frame must be rendered already).
void render_threads(const Field& f, const Camera& cam, SurfaceBuffers& out, int threads, RenderStats* stats,
                    bool antialias = false) {
  std::vector<RenderStats> per(static_cast<size_t>(threads));
  std::atomic<int> next{0};
  auto work = [&](int k) {
    for (;;) {
      const int y = next.fetch_add(1, std::memory_order_relaxed) * render_band_rows;
      if (y >= cam.height()) return;
      if (antialias) antialias_rows(f, cam, out, y, y + render_band_rows);
      else render_rows(f, cam, out, y, y + render_band_rows, &per[size_t(k)]);
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k) pool.emplace_back(work, k);
  work(0);
  for (auto& t : pool) t.join();
  if (stats)
    for (const RenderStats& s : per) *stats += s;
}

// The background buffer as a picture, through the program's one PNG writer.
bool write_png(const std::string& path, const SurfaceBuffers& b) {
  std::string error;
  if (furrow::host::write_png(path, b.background.data(), b.width, b.height, error)) return true;
  std::fprintf(stderr, "%s\n", error.c_str());
  return false;
}

struct Compare {
  long mask_differs = 0;
  int32_t max_depth_diff = 0;
  int32_t deepest_dip = 0;  // over the rays where the masks differ: how far below zero f goes
};
// Where exactly one renderer hits, the ray is scanned in steps of 8 raw units across the box:
// a grazing ray (the only kind allowed to differ) dips at most min_step * L below zero.
Compare compare(const Field& field, const Camera& cam, const SurfaceBuffers& a, const SurfaceBuffers& b) {
  Compare c;
  for (size_t i = 0; i < a.depth.size(); ++i) {
    const bool ha = a.depth[i] != depth_none, hb = b.depth[i] != depth_none;
    if (ha != hb) {
      ++c.mask_differs;
      const int x = int(i % size_t(a.width)), y = int(i / size_t(a.width));
      const Ray r = cam.ray(fx::from_raw((x << 16) + 32768), fx::from_raw((y << 16) + 32768));
      fx tn, tf;
      if (!ray_box(r, field.bounds(), tn, tf)) continue;
      for (int32_t t = tn.raw; t <= tf.raw; t += 8)
        c.deepest_dip = std::max(c.deepest_dip, -field.value(r.origin + r.dir * fx::from_raw(t)).raw);
    } else if (ha) {
      c.max_depth_diff = std::max(c.max_depth_diff, std::abs(a.depth[i] - b.depth[i]));
    }
  }
  return c;
}

// Cost of one Field::value and one Field::gradient at points spread over the box (median of
// five runs of 100k), to relate frame times to the field's own speed.
void field_cost(const Field& f, double& value_ns, double& gradient_ns) {
  const Box b = f.bounds();
  const int n = 100000;
  std::vector<vec3> pts(static_cast<size_t>(n));
  uint32_t h = 12345;
  auto next = [&h](fx lo, fx hi) {
    h = h * 1664525u + 1013904223u;
    return lo + fx::from_raw(int32_t((int64_t(hi.raw - lo.raw) * (h >> 8)) >> 24));
  };
  for (vec3& p : pts) p = {next(b.lo.x, b.hi.x), next(b.lo.y, b.hi.y), next(b.lo.z, b.hi.z)};
  std::vector<double> tv, tg;
  int64_t sink = 0;
  for (int r = 0; r < 5; ++r) {
    auto a = Clock::now();
    for (const vec3& p : pts) sink += f.value(p).raw;
    tv.push_back(ms_since(a) * 1e6 / n);
    a = Clock::now();
    for (const vec3& p : pts) sink += f.gradient(p).x.raw;
    tg.push_back(ms_since(a) * 1e6 / n);
  }
  value_ns = median(tv);
  gradient_ns = median(tg);
  if (sink == 42) std::printf(" ");
}

// A fixed integer workload: on a machine shared with other work its time shows how much of a
// core this run actually got (compare with the same line from a quiet run).
double reference_loop_ms() {
  const auto a = Clock::now();
  uint64_t sink = 0;
  for (uint32_t i = 0; i < 1000000; ++i) sink += isqrt64_bitwise(uint64_t(i) * 0x9E3779B97F4A7C15ull >> 4);
  const double ms = ms_since(a);
  if (sink == 42) std::printf(" ");
  return ms;
}

bool identical(const SurfaceBuffers& a, const SurfaceBuffers& b) {
  return a.depth == b.depth && a.normal == b.normal && a.shade == b.shade && a.background == b.background;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::pair<int, int>> sizes;
  std::vector<std::string> names;
  int repeat = 7, naive_repeat = 3;
  std::string png_dir;
  fx yaw = fx::from_int(30), pitch = fx::from_int(25);
  Projection projection = Projection::perspective;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_render: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--size") {
      int w = 0, h = 0;
      const char* v = next();
      if (std::sscanf(v, "%dx%d", &w, &h) != 2 || w < 1 || h < 1 || w > 8192 || h > 8192) {
        std::fprintf(stderr, "bench_render: --size %s: expected WxH, e.g. 1920x1080\n", v);
        return 2;
      }
      sizes.push_back({w, h});
    } else if (a == "--model") {
      names.push_back(next());
    } else if (a == "--repeat") {
      repeat = std::max(1, std::atoi(next()));
    } else if (a == "--naive-repeat") {
      naive_repeat = std::max(0, std::atoi(next()));
    } else if (a == "--png") {
      png_dir = next();
    } else if (a == "--yaw") {
      yaw = fx::from_int(std::atoi(next()));
    } else if (a == "--pitch") {
      pitch = fx::from_int(std::atoi(next()));
    } else if (a == "--ortho") {
      projection = Projection::orthographic;
    } else {
      std::fprintf(stderr, "bench_render: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  if (sizes.empty()) sizes = {{1280, 800}, {1920, 1080}};
  std::printf("%u hardware threads; each model framed at yaw %d pitch %d, %s\n", std::thread::hardware_concurrency(),
              yaw.to_int_round(), pitch.to_int_round(), projection == Projection::perspective ? "perspective" : "orthographic");
  std::vector<Model> models;
  for (const Model& m : all_models())
    if (names.empty() || std::find(names.begin(), names.end(), m.name) != names.end()) models.push_back(m);
  for (const std::string& n : names) {
    if (std::none_of(models.begin(), models.end(), [&](const Model& m) { return m.name == n; })) {
      std::fprintf(stderr, "bench_render: unknown model %s\n", n.c_str());
      return 2;
    }
  }
  std::printf("reference integer loop: %.1f ms\n", reference_loop_ms());
  {
    // The same loop on both cores at once: close to the line above when the machine really
    // gives two cores; on a shared host the second one is sometimes worth much less, and every
    // two-thread figure below is then slower by the same factor.
    double other = 0;
    std::thread t([&] { other = reference_loop_ms(); });
    const double mine = reference_loop_ms();
    t.join();
    std::printf("reference integer loop on both cores at once: %.1f and %.1f ms\n", mine, other);
  }
  for (const Model& m : models) {
    double v = 0, g = 0;
    field_cost(*m.field, v, g);
    std::printf("%-9s Field::value %6.1f ns, Field::gradient %6.1f ns\n", m.name.c_str(), v, g);
  }

  std::printf("%-9s %-10s %10s %8s %10s %9s %10s %8s %8s %9s %9s %7s %9s\n", "model", "size", "accel2 ms", "+aa2 ms",
              "accel1 ms", "cpu1 ms", "naive1 ms", "n1/a1", "n1/a2", "evals/px", "naive e/px", "hit%", "mask diff");
  for (const auto& [w, h] : sizes) {
    for (const Model& m : models) {
      const Camera cam = Camera::framing(*m.field, yaw, pitch, w, h, projection);
      SurfaceBuffers two, one, naive;
      two.resize(w, h);
      one.resize(w, h);
      naive.resize(w, h);
      std::vector<double> t2, t1, tn, c1, taa;
      RenderStats s_accel, s_naive;
      for (int r = 0; r < repeat; ++r) {
        const auto a = Clock::now();
        render_threads(*m.field, cam, two, 2, nullptr);
        t2.push_back(ms_since(a));
      }
      SurfaceBuffers smooth = two;
      for (int r = 0; r < repeat; ++r) {
        const auto a = Clock::now();
        render_threads(*m.field, cam, smooth, 2, nullptr, true);
        taa.push_back(ms_since(a));
      }
      for (int r = 0; r < repeat; ++r) {
        const auto a = Clock::now();
        const double c = thread_cpu_ms();
        RenderStats s;
        render_rows(*m.field, cam, one, 0, h, &s);
        t1.push_back(ms_since(a));
        c1.push_back(thread_cpu_ms() - c);
        s_accel = s;
      }
      for (int r = 0; r < naive_repeat; ++r) {
        const auto a = Clock::now();
        RenderStats s;
        render_rows_reference(*m.field, cam, naive, 0, h, &s);
        tn.push_back(ms_since(a));
        s_naive = s;
      }
      if (!identical(one, two)) {
        std::fprintf(stderr, "bench_render: %s %dx%d: two-thread frame differs from one-thread frame\n",
                     m.name.c_str(), w, h);
        return 1;
      }
      const double px = double(w) * h;
      const double a2 = median(t2), a1 = median(t1), n1 = median(tn);
      char size[32];
      std::snprintf(size, sizeof size, "%dx%d", w, h);
      if (naive_repeat > 0) {
        const Compare c = compare(*m.field, cam, one, naive);
        const MarchTolerances tol = render_tolerances(*m.field, cam);
        std::printf("%-9s %-10s %10.1f %8.1f %10.1f %9.1f %10.1f %8.2f %8.2f %9.2f %9.2f %7.1f %5ld (%d raw; dip %d of %d)\n",
                    m.name.c_str(), size, a2, median(taa), a1, median(c1), n1, n1 / a1, n1 / a2, double(s_accel.field_evaluations) / px,
                    double(s_naive.field_evaluations) / px, 100.0 * double(s_accel.hits) / px, c.mask_differs,
                    c.max_depth_diff, c.deepest_dip, int((int64_t(tol.min_step.raw) * m.field->lipschitz().raw) >> 16));
      } else {
        std::printf("%-9s %-10s %10.1f %8.1f %10.1f %9.1f %10s %8s %8s %9.2f %9s %7.1f\n", m.name.c_str(), size, a2,
                    median(taa), a1, median(c1), "-", "-", "-", double(s_accel.field_evaluations) / px, "-", 100.0 * double(s_accel.hits) / px);
      }
      {
        // Where the accelerated renderer's evaluations go: cones, stepping along the pixel
        // rays, refining the crossings (per hit pixel), and the gradient calls (per hit pixel).
        const RenderStats& e = s_accel;
        const double hits = e.hits ? double(e.hits) : 1.0;
        std::printf("%-9s %-10s   evaluations: cones %.3f/px, ray steps and placements %.3f/px, refining %.2f/hit, gradients %.3f/px; "
                    "%.2f rays/px, %.0f%% of hits placed between lattice pixels\n",
                    m.name.c_str(), size, double(e.cone_evaluations) / px,
                    double(e.field_evaluations - e.cone_evaluations - e.refine_evaluations) / px,
                    double(e.refine_evaluations) / hits, double(e.gradients) / px, double(e.rays) / px,
                    100.0 * double(e.interpolated) / hits);
      }
      std::fflush(stdout);
      if (!png_dir.empty()) {
        // The picture shows the finished background: render_rows, then the edge pass.
        const std::string path = png_dir + "/render_" + m.name + "_" + size + ".png";
        if (!write_png(path, smooth)) {
          std::fprintf(stderr, "bench_render: %s: cannot write the PNG\n", path.c_str());
          return 1;
        }
        if (naive_repeat > 0) {
          // The naive march's frame beside it (no edge pass on either would differ only there).
          const std::string naive_path = png_dir + "/render_" + m.name + "_" + size + "_naive.png";
          if (!write_png(naive_path, naive)) {
            std::fprintf(stderr, "bench_render: %s: cannot write the PNG\n", naive_path.c_str());
            return 1;
          }
        }
      }
    }
  }
  return 0;
}
