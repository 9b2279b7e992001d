// furrow hatch: paint many motifs (L-system curves or a hand-drawn polyline) onto a model, the
// paper's hatching, headless and deterministic; optionally the skeletons as SVG polylines.

#include <CLI/CLI.hpp>

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "device/hatch/hatch.hpp"
#include "files/files.hpp"
#include "host/commands.hpp"
#include "host/frame_hash.hpp"
#include "host/hatch_options.hpp"
#include "host/model.hpp"
#include "host/motif_file.hpp"
#include "host/platform.hpp"
#include "host/png.hpp"
#include "host/scene_options.hpp"
#include "host/session.hpp"
#include "host/svg.hpp"
#include "host/values.hpp"

namespace furrow::host {

namespace {

struct HatchCommandOptions {
  std::string model = default_model_spec;
  std::string size = format_size(default_size);
  std::string view;  // empty: the model's preferred view
  HatchOptionText hatch;
  int budget = HatchPainter::frame_budget;
  std::string output;
  std::string svg;
  bool stats = false;
};

// Wall time is what a frame waits; the thread's CPU time is the work itself, which a loaded
// machine does not stretch (a preempted increment shows in the first, not in the second).
double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e6 + double(ts.tv_nsec) / 1e3;
}

double percentile(const std::vector<double>& sorted, double p) {
  return sorted.empty() ? 0.0 : sorted[std::min(sorted.size() - 1, size_t(p * double(sorted.size() - 1) + 0.5))];
}

struct PaintTimes {
  int64_t background_us = 0, painting_us = 0;
  double painting_cpu_us = 0;
  std::vector<double> increments, increments_cpu;  // sorted
};

void print_hatch_stats(const HatchPainter& painter, const Canvas& canvas, const PaintTimes& t, int budget) {
  const HatchProgress& pr = painter.progress();
  std::printf("stats: background %.1f ms; painting %.1f ms (thread CPU time %.1f ms): %d motifs (%d skipped), %llu turtle "
              "steps, %d skeleton points\n",
              double(t.background_us) / 1000.0, double(t.painting_us) / 1000.0, t.painting_cpu_us / 1000.0,
              pr.motifs_done, pr.motifs_skipped, static_cast<unsigned long long>(pr.turtle_steps), canvas.skeleton_size());
  std::printf("stats: %zu increments of %d steps: median %.2f ms, p99 %.2f ms, max %.2f ms; thread CPU time median %.2f ms, "
              "p99 %.2f ms, max %.2f ms\n",
              t.increments.size(), budget, percentile(t.increments, 0.5) / 1000.0, percentile(t.increments, 0.99) / 1000.0,
              percentile(t.increments, 1.0) / 1000.0, percentile(t.increments_cpu, 0.5) / 1000.0,
              percentile(t.increments_cpu, 0.99) / 1000.0, percentile(t.increments_cpu, 1.0) / 1000.0);
  const TurtleCounters& k = painter.turtle_counters();
  std::printf("stats: settles: %llu values, %llu gradients, %llu to the locator, %llu rescaled, %llu walked again shorter\n",
              static_cast<unsigned long long>(k.values), static_cast<unsigned long long>(k.gradients),
              static_cast<unsigned long long>(k.locator), static_cast<unsigned long long>(k.rescaled),
              static_cast<unsigned long long>(k.shortened));
}

// Paints to the end, an increment of `budget` sub-steps at a time (as the kiosk does per frame),
// timing each.
void paint_all(HatchPainter& painter, Canvas& canvas, int budget, PaintTimes& t) {
  const int64_t start = monotonic_us();
  const double cpu_start = thread_cpu_us();
  while (!painter.finished()) {
    const int64_t a = monotonic_us();
    const double c = thread_cpu_us();
    painter.run(budget);
    t.increments_cpu.push_back(thread_cpu_us() - c);
    t.increments.push_back(double(monotonic_us() - a));
    canvas.dirty().clear();
    if (quit_requested()) throw CommandError("interrupted");
  }
  t.painting_us = monotonic_us() - start;
  t.painting_cpu_us = thread_cpu_us() - cpu_start;
  std::sort(t.increments.begin(), t.increments.end());
  std::sort(t.increments_cpu.begin(), t.increments_cpu.end());
}

// The picture and its SVG are put in place together or not at all.
void write_outputs(const HatchCommandOptions& o, const Canvas& canvas, const PenStyle& style) {
  std::string error;
  std::vector<uint8_t> png;
  if (!encode_png(canvas.framebuffer(), canvas.width(), canvas.height(), png, o.output, error)) throw CommandError(error);
  files::AtomicFile png_file, svg_file;
  if (!png_file.open(o.output, error)) throw CommandError(error);
  png_file.write(png.data(), png.size());
  if (o.svg.empty()) {
    if (!png_file.commit(error)) throw CommandError(error);
    return;
  }
  if (!svg_file.open(o.svg, error)) throw CommandError(error);
  svg_file.write(skeleton_svg(canvas, style));
  if (!files::commit_together({&png_file, &svg_file}, error)) throw CommandError(error);
}

void run_hatch(const HatchCommandOptions& o) {
  std::string error;
  std::vector<std::string> outputs{o.output};
  if (!o.svg.empty()) outputs.push_back(o.svg);
  if (!files::check_outputs({o.model, o.hatch.motif}, outputs, error)) throw CommandError(error);
  const Size size = parse_size(o.size);
  std::optional<ViewAngles> asked_view;
  if (!o.view.empty()) asked_view = parse_view(o.view);
  const Motif motif = load_motif(o.hatch.motif, true);
  check_motif_order(motif, with_motif_look(o.hatch).order);
  Model model = Model::load(o.model);
  HatchParams params = resolve_hatch_params(o.hatch, model);

  const ViewAngles view = asked_view ? *asked_view : model.preferred_view();
  Session session(std::move(model), size, view);
  fit_hatch_to_view(params, session.model(), session.camera());
  PaintTimes times;
  const int64_t t0 = monotonic_us();
  session.render_background();
  session.canvas().dirty().clear();
  times.background_us = monotonic_us() - t0;

  std::unique_ptr<HatchPainter> painter =
      motif.is_polyline()
          ? std::make_unique<HatchPainter>(session.canvas(), motif.polyline.data(), int(motif.polyline.size()), params)
          : std::make_unique<HatchPainter>(session.canvas(), motif.lsystem, params);
  paint_all(*painter, session.canvas(), o.budget, times);

  const Canvas& canvas = session.canvas();
  write_outputs(o, canvas, params.style);
  std::printf("hash: %s\n", hash_hex(frame_hash(canvas.framebuffer(), canvas.width(), canvas.height())).c_str());
  if (o.stats) print_hatch_stats(*painter, canvas, times, o.budget);
  std::fflush(stdout);
}

}  // namespace

void add_hatch_command(CLI::App& app) {
  auto o = std::make_shared<HatchCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "hatch", "Hatch a model with motifs walked by the surface turtle (the paper's procedure); write a PNG, "
               "optionally an SVG of the visible skeletons, and print the frame's hash.");
  add_model_option(cmd, o->model)->capture_default_str();
  add_hatch_options(cmd, o->hatch);
  add_size_option(cmd, o->size, "Image size in pixels")->capture_default_str();
  add_view_option(cmd, o->view);
  cmd->add_option("--budget", o->budget, "Work per increment (one kiosk frame), in turtle sub-steps")
      ->check(CLI::Range(1, 10000000))->capture_default_str();
  cmd->add_option("-o,--output", o->output, "PNG file to write")->type_name("FILE")->required();
  cmd->add_option("--svg", o->svg, "Also write the visible skeletons as SVG polylines")->type_name("FILE");
  cmd->add_flag("--stats", o->stats, "Print timings: background, painting, increment latency");
  cmd->footer(
      "Motif files: L-system text (see docs/MOTIFS.md), or 'furrow-polyline 1' followed by one\n"
      "'TURN_DEGREES FORWARD' pair per line for a hand-drawn motif.");
  cmd->callback([o] { run_hatch(*o); });
}

}  // namespace furrow::host

