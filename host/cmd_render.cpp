// furrow render: one frame, headless and deterministic.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "files/files.hpp"
#include "host/commands.hpp"
#include "host/frame_hash.hpp"
#include "host/model.hpp"
#include "host/platform.hpp"
#include "host/png.hpp"
#include "host/recordings.hpp"
#include "host/scene_options.hpp"
#include "host/session.hpp"
#include "host/stroke_feeder.hpp"
#include "host/values.hpp"

namespace furrow::host {

namespace {

struct RenderOptions {
  std::string model;
  std::string replay;
  std::string size = format_size(default_size);
  std::string view;  // empty: the model's preferred view
  std::string output;
  int threads = 0;
  bool stats = false;
};

void run_render(const RenderOptions& o) {
  // Everything that can be refused is checked before the (long) rendering starts.
  std::string error;
  if (!files::check_outputs({o.model, o.replay}, {o.output}, error)) throw CommandError(error);
  const Size size = parse_size(o.size);
  std::optional<ViewAngles> asked_view;
  if (!o.view.empty()) asked_view = parse_view(o.view);
  Model model = Model::load(o.model);
  std::unique_ptr<hal::PenSource> source;
  if (!o.replay.empty()) source = open_recording(o.replay, hal::ReplayOptions{hal::ReplayPace::fast});

  const ViewAngles view = asked_view ? *asked_view : model.preferred_view();
  Session session(std::move(model), size, view);
  const int64_t t0 = monotonic_us();
  const RenderStats render_stats = session.render_background(o.threads);
  const int64_t t1 = monotonic_us();
  uint64_t samples = 0, strokes = 0;
  if (source) {
    StrokeFeeder feeder(std::move(source), size);
    feeder.play_to_end(session.canvas());
    samples = feeder.samples_read();
    strokes = feeder.strokes();
  }
  const int64_t t2 = monotonic_us();

  const Canvas& canvas = session.canvas();
  const uint64_t hash = frame_hash(canvas.framebuffer(), canvas.width(), canvas.height());
  if (!write_png(o.output, canvas.framebuffer(), canvas.width(), canvas.height(), error)) throw CommandError(error);
  std::printf("hash: %s\n", hash_hex(hash).c_str());
  if (o.stats) {
    std::printf("stats: background %dx%d in %.1f ms (%llu rays, %llu field evaluations)\n", size.width, size.height,
                double(t1 - t0) / 1000.0, static_cast<unsigned long long>(render_stats.rays),
                static_cast<unsigned long long>(render_stats.field_evaluations));
    std::printf("stats: replay %llu samples, %llu strokes, %d skeleton points in %.1f ms\n",
                static_cast<unsigned long long>(samples), static_cast<unsigned long long>(strokes),
                canvas.skeleton_size(), double(t2 - t1) / 1000.0);
  }
  std::fflush(stdout);
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto options = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand(
      "render", "Render a model headless, replay a pen recording onto it as fast as possible, write a PNG and print "
                "the frame's hash.");
  add_model_option(cmd, options->model)->required();
  cmd->add_option("--replay", options->replay, "Pen recording (.fpen) to draw onto the model")->type_name("FILE");
  add_size_option(cmd, options->size, "Image size in pixels")->capture_default_str();
  add_view_option(cmd, options->view);
  cmd->add_option("-o,--output", options->output, "PNG file to write (replaced atomically)")->type_name("FILE")->required();
  add_threads_option(cmd, options->threads);
  cmd->add_flag("--stats", options->stats, "Also print timings and counts");
  cmd->footer(
      "Prints 'hash: <16 hex digits>': FNV-1a 64 over the final frame's pixels, each taken as a little-endian\n"
      "32-bit 0xAARRGGBB value, row by row from the top. Equal inputs give equal hashes on every machine.");
  cmd->callback([options] { run_render(*options); });
}

}  // namespace furrow::host
