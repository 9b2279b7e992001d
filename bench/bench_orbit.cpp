// Turning the object in the kiosk: the coarse frame shown while the pen drags (the background at
// a quarter of the resolution on each side, the strokes laid again on it, enlarged) and the
// full-quality frame after release (the background rendered again at full size, the strokes
// laid again), side by side with today's full background render of a fixed view, in one run.
// Then undo with many strokes in force: the region of the undone stroke laid again (the strokes
// reaching into it, clipped to it) against the whole drawing laid again, alternating.
//
//   build/bin/bench_orbit [--model SPEC] [--size WxH] [--threads N] [--frames N] [--undo-strokes N]
//
// Defaults: builtin:head, 1920x1080, 2 threads, 30 frames of a drag of 3 degrees a frame,
// 200 strokes under the undo. Turning and undo are each measured twice: the visitor's strokes
// alone, then over the kiosk's default hatching (--hatch gosper) as the kiosk keeps it.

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
#include "host/hatch_options.hpp"
#include "host/kiosk/history.hpp"
#include "host/kiosk/orbit.hpp"
#include "host/motif_file.hpp"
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

// `count` short strokes on a grid over the middle of the view, each kept in `history`.
void draw_grid(Canvas& c, int count, History& history) {
  StrokeParams p;
  p.turtle.max_substep = c.camera().pixel_size_at(dot(c.field().bounds().center() - c.camera().eye(), c.camera().forward())) * 3 / 2;
  StrokeWalker w(c, p);
  int side = 1;
  while (side * side < count) ++side;
  const double x0 = c.width() * 0.35, y0 = c.height() * 0.2, step_x = c.width() * 0.3 / side, step_y = c.height() * 0.6 / side;
  for (int k = 0; k < count; ++k) {
    const double x = x0 + (k % side) * step_x, y = y0 + (k / side) * step_y;
    w.begin(Brush{}, uint32_t(k));
    for (int i = 0; i <= 20; ++i) w.to(px(x + step_x * 0.8 * i / 20), px(y + step_y * 0.5 * i / 20), fx::ratio(3, 4), int64_t(i) * 5000);
    w.end();
    history.add_stroke(Stroke{w.brush(), w.seed(), w.points()});
  }
}

// Undo of the last stroke: its region laid again, against the whole drawing laid again (as undo
// did before, composited once); with
// `under`, the kiosk's hatching lies under the strokes (laid again with them).
void bench_undo(Canvas& canvas, int count, int rounds, const Underlay* under) {
  canvas.clear_ink();
  History history;
  history.set_underlay(under);
  if (under)
    for (const Stroke& piece : *under) draw_stroke(canvas, piece);
  draw_grid(canvas, count, history);
  size_t points = 0;
  for (const Stroke* s : history.in_force()) points += s->points.size();
  std::vector<double> region, whole, region_cpu, whole_cpu;
  for (int i = 0; i < rounds; ++i) {
    auto t0 = Clock::now();
    double c0 = cpu_ms();
    history.undo(canvas);
    region.push_back(ms_since(t0));
    region_cpu.push_back(cpu_ms() - c0);
    history.redo(canvas);
    t0 = Clock::now();
    c0 = cpu_ms();
    canvas.clear_ink();
    for (const Stroke* s : history.in_force()) lay_stroke(canvas, *s);
    canvas.flush();
    whole.push_back(ms_since(t0));
    whole_cpu.push_back(cpu_ms() - c0);
  }
  history.undo(canvas);
  const double r = median(region), w = median(whole), rc = median(region_cpu), wc = median(whole_cpu);
  std::printf("undo with %d strokes in force%s (%zu skeleton points; %zu strokes laid again, median of %d):\n", count,
              under ? " over the hatching" : "", points, history.relaid(), rounds);
  std::printf("whole drawing laid again (before): %7.2f ms          %7.2f ms\n", w, wc);
  std::printf("undone stroke's region laid again: %7.2f ms (%.1fx)  %7.2f ms (%.1fx)\n", r, w / r, rc, wc / rc);
}

// The kiosk's default --hatch (gosper, the motif's look) painted on the view, as the kiosk keeps
// its skeleton; the canvas is left without ink.
Underlay paint_hatching(Session& session) {
  Canvas& canvas = session.canvas();
  HatchOptionText text;
  const Motif motif = load_motif(text.motif, false);
  HatchParams params = resolve_hatch_params(with_motif_look(text), session.model());
  fit_hatch_to_view(params, session.model(), canvas.camera());
  Underlay hatch;
  HatchPainter painter(canvas, motif.lsystem, params);
  while (!painter.finished()) {
    const int from = canvas.skeleton_size();
    painter.run(HatchPainter::frame_budget);
    keep_skeleton_pieces(canvas, from, skeleton_brush(params), hatch);
  }
  canvas.clear_ink();
  return hatch;
}

// A drag of 3 degrees a frame: today's full render of the view, the coarse turning frame, and
// every fifth frame the full-quality frame after release, interleaved so the machine's load
// falls on all alike.
void bench_turning(Canvas& canvas, ViewAngles start, const StrokeList& strokes, int threads, int frames) {
  std::vector<double> full, coarse, settle, full_cpu, coarse_cpu, settle_cpu;
  OrbitView orbit(canvas);
  size_t points = 0;
  for (const Stroke* st : strokes) points += st->points.size();
  for (int i = 0; i < frames; ++i) {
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
  orbit.settle(start, strokes, threads);
  const double f = median(full), c = median(coarse), s = median(settle);
  const double fc = median(full_cpu), cc = median(coarse_cpu), sc = median(settle_cpu);
  std::printf("turning, %zu strokes laid again (%zu skeleton points), %d frames:\n", strokes.size(), points, frames);
  std::printf("                                   wall median       CPU median (all threads)\n");
  std::printf("full background render (today):  %7.1f ms          %7.1f ms\n", f, fc);
  std::printf("coarse turning frame (1/%d):      %7.1f ms (%.1fx)  %7.1f ms (%.1fx)  %.1f frames/s on %d free cores\n",
              OrbitView::preview_factor, c, f / c, cc, fc / cc, 1000 * threads / cc, threads);
  std::printf("full-quality frame after release: %7.1f ms          %7.1f ms  (%.0f ms on %d free cores)\n", s, sc,
              sc / threads, threads);
}

}  // namespace

int main(int argc, char** argv) {
  std::string spec = "builtin:head";
  Size size{1920, 1080};
  int threads = 2, frames = 30, undo_strokes = 200;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--model")) spec = argv[i + 1];
    else if (!std::strcmp(argv[i], "--size")) size = parse_size(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--frames")) frames = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--undo-strokes")) undo_strokes = std::atoi(argv[i + 1]);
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
  std::printf("%s %dx%d, %d threads\n", spec.c_str(), size.width, size.height, threads);
  const Underlay hatch = paint_hatching(session);
  const std::vector<Stroke> drawn = draw_some(canvas);
  StrokeList strokes;
  for (const Stroke& s : drawn) strokes.push_back(&s);
  bench_turning(canvas, start, strokes, threads, frames);
  StrokeList over_hatch;
  for (const Stroke& piece : hatch) over_hatch.push_back(&piece);
  strokes.insert(strokes.begin(), over_hatch.begin(), over_hatch.end());
  bench_turning(canvas, start, strokes, threads, frames);  // over the kiosk's default hatching
  if (undo_strokes > 0) {
    bench_undo(canvas, undo_strokes, frames, nullptr);
    bench_undo(canvas, undo_strokes, frames, &hatch);
  }
  return 0;
}
