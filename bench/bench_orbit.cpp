// Turning the object in the kiosk: the coarse frame shown while the pen drags (the background at
// a quarter of the resolution on each side, the strokes laid again on it, enlarged) and the
// full-quality frame after release (the background rendered again at full size, the strokes
// laid again), side by side with today's full background render of a fixed view, in one run.
//
//   build/bin/bench_orbit [--model SPEC] [--size WxH] [--threads N] [--frames N]
//
// Defaults: builtin:head, 1920x1080, 2 threads, 30 frames of a drag of 3 degrees a frame.

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "device/stroke/stroke.hpp"
#include "host/background_job.hpp"
#include "host/kiosk/orbit.hpp"
#include "host/session.hpp"

using namespace furrow;
using namespace furrow::host;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// CPU time of the whole process (all render threads): on a machine shared with other work it
// still shows what a frame costs.
double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0 : (n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2);
}

fx px(double v) { return fx::from_raw(int32_t(v * 65536)); }

// Ten strokes across the middle of the view, as a visitor's drawing.
std::vector<Stroke> draw_some(Canvas& c) {
  std::vector<Stroke> out;
  StrokeParams p;
  p.turtle.max_substep = c.camera().pixel_size_at(dot(c.field().bounds().center() - c.camera().eye(), c.camera().forward())) * 3 / 2;
  StrokeWalker w(c, p);
  const double cx = c.width() / 2.0, cy = c.height() / 2.0, r = c.height() / 4.0;
  for (int k = 0; k < 10; ++k) {
    w.begin(Brush{}, uint32_t(k));
    for (int i = 0; i <= 60; ++i) {
      const double t = i / 60.0;
      w.to(px(cx - r + 2 * r * t), px(cy - r + k * r / 5 + 20 * t), fx::ratio(3, 4), int64_t(i) * 5000);
    }
    w.end();
    out.push_back(Stroke{w.brush(), w.seed(), w.points()});
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string spec = "builtin:head";
  Size size{1920, 1080};
  int threads = 2, frames = 30;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--model")) spec = argv[i + 1];
    else if (!std::strcmp(argv[i], "--size")) size = parse_size(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--frames")) frames = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "bench_orbit: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  Model model = Model::load(spec);
  const ViewAngles start = model.preferred_view();
  Session session(std::move(model), size, start);
  Canvas& canvas = session.canvas();
  session.render_background(threads);
  const std::vector<Stroke> drawn = draw_some(canvas);
  StrokeList strokes;
  for (const Stroke& s : drawn) strokes.push_back(&s);

  std::vector<double> full, coarse, settle, full_cpu, coarse_cpu, settle_cpu;
  OrbitView orbit(canvas);
  for (int i = 0; i < frames; ++i) {
    // Today's full render of the same view, interleaved so the machine's load hits both alike.
    auto t0 = Clock::now();
    double c0 = cpu_ms();
    {
      BackgroundJob job(canvas, threads);
      job.wait();
    }
    full.push_back(ms_since(t0));
    full_cpu.push_back(cpu_ms() - c0);
    const ViewAngles v{start.yaw - fx::from_int(3 * (i + 1)), start.pitch + fx::ratio(i, 3)};
    t0 = Clock::now();
    c0 = cpu_ms();
    orbit.preview(v, strokes, threads);
    coarse.push_back(ms_since(t0));
    coarse_cpu.push_back(cpu_ms() - c0);
    if (i % 5 == 4) {
      t0 = Clock::now();
      c0 = cpu_ms();
      orbit.settle(v, strokes, threads);
      settle.push_back(ms_since(t0));
      settle_cpu.push_back(cpu_ms() - c0);
    }
  }
  const double f = median(full), c = median(coarse), s = median(settle);
  std::printf("%s %dx%d, %d threads, %d frames, %zu strokes (%zu skeleton points)\n", spec.c_str(), size.width,
              size.height, threads, frames, strokes.size(), drawn.empty() ? 0 : drawn[0].points.size() * drawn.size());
  const double fc = median(full_cpu), cc = median(coarse_cpu), sc = median(settle_cpu);
  std::printf("                                   wall median       CPU median (all threads)\n");
  std::printf("full background render (today):  %7.1f ms          %7.1f ms\n", f, fc);
  std::printf("coarse turning frame (1/%d):      %7.1f ms (%.1fx)  %7.1f ms (%.1fx)  %.1f frames/s on %d free cores\n",
              OrbitView::preview_factor, c, f / c, cc, fc / cc, 1000 * threads / cc, threads);
  std::printf("full-quality frame after release: %7.1f ms          %7.1f ms  (%.0f ms on %d free cores)\n", s, sc,
              sc / threads, threads);
  return 0;
}
