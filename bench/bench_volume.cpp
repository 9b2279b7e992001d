// Field evaluation cost per model, fixed point against a double-precision implementation of the
// same fields, and two checks that only make sense with a double reference at hand:
//
//   bench_volume                  timings (median of 7 runs) and fixed-vs-double agreement
//   bench_volume --lipschitz      largest |f(a) - f(b)| / |a - b| found for each model
//   bench_volume --preview F.png  a quick ray-cast picture of every builtin model (host side)
//
// The double seashell follows device/volume/seashell.cpp step by step with libm functions, so
// the timing ratio is the cost of doing it in integers and the value difference is the error of
// the fast integer kernels.
#include <png.h>

#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "device/volume/volume.hpp"
#include "tests/support/volume_reference.hpp"

using namespace furrow;
using furrow::reference::D3;
namespace ref = furrow::reference;
using ref::to_d;
using ref::to_fx;

namespace {

// ---------------------------------------------------------------------------------------------

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The points a sphere-tracing renderer evaluates, in the order it evaluates them: rays through
// a 4:3 image of the model in scanline order (3 units away, framing its box), each marched with
// steps f / L from where it enters the box until it hits or leaves. Coherent like a real frame,
// so branch prediction and caches behave as they do in the renderer.
std::vector<D3> marcher_points(const Field& f, size_t n) {
  const Box b = f.bounds();
  const D3 lo = to_d(b.lo), hi = to_d(b.hi), centre = (lo + hi) * 0.5;
  const double radius = len(hi - lo) * 0.5, lip = to_d(f.lipschitz());
  const D3 eye = centre + D3{0.9, 0.5, 2.6};
  const D3 fwd = unit(centre - eye);
  const D3 right = unit(D3{-fwd.z, 0, fwd.x});
  const D3 up{right.y * fwd.z - right.z * fwd.y, right.z * fwd.x - right.x * fwd.z, right.x * fwd.y - right.y * fwd.x};
  std::vector<D3> pts;
  const int w = 320, h = 240;
  for (int pass = 0; pts.size() < n; ++pass) {
    for (int y = 0; y < h && pts.size() < n; ++y) {
      for (int x = 0; x < w && pts.size() < n; ++x) {
        const double half = radius / len(centre - eye) * 1.15;
        const double px = (x + 0.5 + 0.37 * pass - w / 2.0) / (h / 2.0) * half, py = (h / 2.0 - y - 0.5) / (h / 2.0) * half;
        const D3 d = unit(fwd + right * px + up * py);
        const double t_in = len(centre - eye) - radius, t_out = len(centre - eye) + radius;
        for (double t = t_in; t < t_out && pts.size() < n;) {
          const D3 p = eye + d * t;
          pts.push_back(p);
          const double v = to_d(f.value(to_fx(p)));
          if (v < 1e-4) break;
          t += std::max(v / lip, 1e-4);
        }
      }
    }
  }
  return pts;
}

// Thread CPU time, so time spent descheduled on a shared machine does not count.
double thread_ns() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e9 + double(ts.tv_nsec);
}

template <class Fn>
double time_ns(size_t n, Fn&& fn) {
  const double t0 = thread_ns();
  fn();
  return (thread_ns() - t0) / double(n);
}

volatile int64_t sink;

int run_timings() {
  const size_t n = 200000;
  std::printf("%-10s %12s %12s %8s %14s %16s\n", "model", "fx value ns", "double ns", "ratio", "fx gradient ns",
              "max |fx-double|");
  struct Model {
    const char* name;
    double (*reference)(D3);
  };
  const Model models[] = {
      {"seashell", [](D3 p) { return ref::seashell(p, 0.01); }},
      {"sphere", ref::sphere},
      {"torus", ref::torus},
      {"csg", ref::csg},
  };
  for (const Model& m : models) {
    const Field& f = *builtin_model(m.name);
    const std::vector<D3> pts = marcher_points(f, n);
    std::vector<vec3> fpts(n);
    for (size_t i = 0; i < n; ++i) fpts[i] = to_fx(pts[i]);
    std::vector<D3> dpts(n);
    for (size_t i = 0; i < n; ++i) dpts[i] = to_d(fpts[i]);  // same points, exactly
    // Fixed and double runs alternate so both see the same machine load.
    std::vector<double> runs_fx, runs_grad, runs_d;
    for (int r = 0; r < 7; ++r) {
      runs_fx.push_back(time_ns(n, [&] {
        int64_t acc = 0;
        for (const vec3& p : fpts) acc += f.value(p).raw;
        sink = acc;
      }));
      runs_grad.push_back(time_ns(n, [&] {
        int64_t acc = 0;
        for (const vec3& p : fpts) acc += f.gradient(p).x.raw;
        sink = acc;
      }));
      if (m.reference != nullptr) {
        runs_d.push_back(time_ns(n, [&] {
          double acc = 0;
          for (const D3& p : dpts) acc += m.reference(p);
          sink = int64_t(acc);
        }));
      }
    }
    const double t_fx = median(runs_fx), t_grad = median(runs_grad);
    double max_err = 0;
    if (m.reference != nullptr) {
      const double t_d = median(runs_d);
      for (size_t i = 0; i < n; ++i) max_err = std::max(max_err, std::fabs(to_d(f.value(fpts[i])) - m.reference(dpts[i])));
      std::printf("%-10s %12.1f %12.1f %8.2f %14.1f %13.2e (%.1f ulp)\n", m.name, t_fx, t_d, t_fx / t_d, t_grad, max_err,
                  max_err * 65536);
    } else {
      std::printf("%-10s %12.1f %12s %8s %14.1f %16s\n", m.name, t_fx, "-", "-", t_grad, "-");
    }
  }
  return 0;
}

// Values round to 1/65536, so the shortest pairs (0.002 apart) can show slopes up to 0.008
// above the true one; a bound below the slope found by more than that would be dishonest.
int run_lipschitz() {
  std::mt19937_64 rng(7);
  for (const char* const* name = builtin_model_names(); *name != nullptr; ++name) {
    const Field& f = *builtin_model(*name);
    std::uniform_real_distribution<double> u(-1.3, 1.3), dir(-1, 1);
    double worst = 0;
    for (int i = 0; i < 2000000; ++i) {
      const D3 a{u(rng), u(rng), u(rng)};
      const D3 d = unit(D3{dir(rng), dir(rng), dir(rng)}) * (i % 2 ? 0.002 : 0.02);
      const vec3 fa = to_fx(a), fb = to_fx(a + d);
      const double dist = len(to_d(fb) - to_d(fa));
      if (dist == 0) continue;
      worst = std::max(worst, std::fabs(to_d(f.value(fa)) - to_d(f.value(fb))) / dist);
    }
    std::printf("%-10s lipschitz() %.4f   largest slope found %.4f\n", *name, to_d(f.lipschitz()), worst);
  }
  return 0;
}

bool write_png(const char* path, int width, int height, const std::vector<uint8_t>& rgb) {
  FILE* file = std::fopen(path, "wb");
  if (file == nullptr) return false;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(file);
    return false;
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) png_write_row(png, &rgb[size_t(y) * size_t(width) * 3]);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return std::fclose(file) == 0;
}

// A throwaway ray caster (sphere tracing in double over the fixed field) for looking at models
// before and independently of the renderer.
int run_preview(const char* path) {
  const int w = 360, h = 360;
  std::vector<const char*> names;
  for (const char* const* n = builtin_model_names(); *n != nullptr; ++n) names.push_back(*n);
  const int views = 3;
  const int width = w * views, height = h * int(names.size());
  std::vector<uint8_t> img(size_t(width) * height * 3, 0);
  for (size_t mi = 0; mi < names.size(); ++mi) {
    const Field& f = *builtin_model(names[mi]);
    const double lip = to_d(f.lipschitz());
    for (int view = 0; view < views; ++view) {
      const double yaw = 0.5 + 2.1 * view, pitch = view == 2 ? 0.9 : 0.3;
      const D3 fwd{-std::sin(yaw) * std::cos(pitch), -std::sin(pitch), -std::cos(yaw) * std::cos(pitch)};
      const D3 eye = fwd * -4.0;
      const D3 right = unit(D3{-fwd.z, 0, fwd.x});
      const D3 up{right.y * fwd.z - right.z * fwd.y, right.z * fwd.x - right.x * fwd.z, right.x * fwd.y - right.y * fwd.x};
      const D3 light = unit(fwd * -1.0 + up * 0.7 - right * 0.5);
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          const double px = (x + 0.5 - w / 2.0) / (h / 2.0) * 0.3, py = -(y + 0.5 - h / 2.0) / (h / 2.0) * 0.3;
          const D3 d = unit(fwd + right * px + up * py);
          double t = 2.0;
          bool hit = false;
          D3 p{};
          for (int s = 0; s < 300 && t < 6.5; ++s) {
            p = eye + d * t;
            const double v = to_d(f.value(to_fx(p)));
            if (v < 2e-4) { hit = true; break; }
            t += v / lip;
          }
          uint8_t c = 236;
          if (hit) {
            const D3 n = unit(to_d(f.gradient(to_fx(p))));
            c = uint8_t(255 * (0.12 + 0.88 * std::max(0.0, dot(n, light))));
          }
          uint8_t* o = &img[(size_t(y + h * int(mi)) * width + size_t(x + w * view)) * 3];
          o[0] = o[1] = o[2] = c;
          if (!hit) { o[0] = 238; o[1] = 234; o[2] = 226; }
        }
      }
    }
  }
  if (!write_png(path, width, height, img)) {
    std::fprintf(stderr, "bench_volume: cannot write %s\n", path);
    return 1;
  }
  std::printf("wrote %s\n", path);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "--lipschitz") == 0) return run_lipschitz();
  if (argc >= 3 && std::strcmp(argv[1], "--preview") == 0) return run_preview(argv[2]);
  if (argc >= 2) {
    std::fprintf(stderr, "usage: bench_volume [--lipschitz | --preview OUT.png]\n");
    return 2;
  }
  return run_timings();
}
