// furrow kiosk: the installation itself. A full-screen view of the object that visitors paint on.

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "device/hatch/hatch.hpp"
#include "device/lsystem/lsystem.hpp"
#include "hal/settings/settings.hpp"
#include "host/commands.hpp"
#include "host/pen_options.hpp"
#include "host/display/display.hpp"
#include "host/png.hpp"
#include "host/session.hpp"

namespace furrow::host {

namespace {

// A motif whose expansion is longer than this is refused (as furrow hatch does).
constexpr uint64_t max_hatch_commands = 4'000'000;

struct KioskOptions {
  std::string model = default_model_spec;
  std::string view;  // empty: the model's preferred view
  std::string size;
  std::string windowed;
  std::string replay;
  std::string pen;
  std::string config;
  std::map<std::string, std::string> pen_settings;  // --pressure-curve and the rest, by key
  bool demo = false;
  // Motif hatching painted over the object after it appears, a frame's budget at a time.
  std::string hatch;
  int hatch_order = 3;
  int hatch_count = 200;
  std::string hatch_size = "0.12";
  uint32_t hatch_seed = 0;
  bool exit_when_done = false;
  std::string snapshot;
  bool stats = false;
  bool full_frame_upload = false;
  int threads = 0;
};

std::string default_snapshot_path() {
  const char* runtime = std::getenv("XDG_RUNTIME_DIR");
  const std::string folder = runtime && *runtime ? runtime : "/tmp";
  return folder + "/furrow-kiosk.png";
}

void sleep_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

DisplayStats minus(const DisplayStats& a, const DisplayStats& b) {
  DisplayStats d;
  d.frames_presented = a.frames_presented - b.frames_presented;
  d.frames_with_upload = a.frames_with_upload - b.frames_with_upload;
  d.rects_uploaded = a.rects_uploaded - b.rects_uploaded;
  d.bytes_uploaded = a.bytes_uploaded - b.bytes_uploaded;
  d.full_frame_bytes = a.full_frame_bytes - b.full_frame_bytes;
  d.max_bytes_in_frame = a.max_bytes_in_frame;
  d.upload_us = a.upload_us - b.upload_us;
  return d;
}

void print_stats(const Display& display, const DisplayStats& drawing, const StrokeFeeder* feeder) {
  const DisplayStats& all = display.stats();
  const auto u = [](uint64_t v) { return static_cast<unsigned long long>(v); };
  std::printf("stats: video driver %s, renderer %s, frame %dx%d, refresh %d Hz%s\n", display.driver().c_str(),
              display.renderer_name().c_str(), display.frame_width(), display.frame_height(), display.refresh_hz(),
              display.headless() ? " (headless: simulated frame clock)" : "");
  std::printf("stats: frames presented %llu, upload batches %llu, rectangles %llu\n", u(all.frames_presented),
              u(all.frames_with_upload), u(all.rects_uploaded));
  std::printf("stats: uploaded %llu bytes in total, %llu in the largest batch, %.1f ms in SDL_UpdateTexture\n",
              u(all.bytes_uploaded), u(all.max_bytes_in_frame), double(all.upload_us) / 1000.0);
  const double ratio = drawing.full_frame_bytes ? double(drawing.bytes_uploaded) / double(drawing.full_frame_bytes) : 0.0;
  std::printf("stats: while drawing: %llu batches, %llu bytes uploaded (%.0f per batch); full frames would be %llu "
              "bytes (%.0f per batch); dirty/full = %.3g\n",
              u(drawing.frames_with_upload), u(drawing.bytes_uploaded),
              drawing.frames_with_upload ? double(drawing.bytes_uploaded) / double(drawing.frames_with_upload) : 0.0,
              u(drawing.full_frame_bytes),
              drawing.frames_with_upload ? double(drawing.full_frame_bytes) / double(drawing.frames_with_upload) : 0.0,
              ratio);
  if (feeder) {
    std::printf("stats: pen samples %llu, strokes %llu\n", u(feeder->samples_read()), u(feeder->strokes()));
  }
}

void run_kiosk(const KioskOptions& o) {
  install_quit_signal_handlers();

  // Refuse bad input before anything opens on screen.
  std::string error;
  if (!o.snapshot.empty() && !check_output_path(o.snapshot, error)) throw CommandError(error);
  // Pen settings: the configuration file, then the command line over it.
  hal::settings::PenSettings pen_settings;
  const std::string config = o.config.empty() ? hal::settings::default_config_file() : o.config;
  {
    if (!config.empty() && !hal::settings::load_file(config, pen_settings, error)) throw CommandError(error);
    hal::settings::PenSettings given;
    if (!hal::settings::from_options(o.pen_settings, given, error)) throw CommandError(error);
    pen_settings.merge(given);
  }
  std::optional<Size> size, window;
  if (!o.size.empty()) size = parse_size(o.size);
  if (!o.windowed.empty()) window = parse_size(o.windowed, "--windowed");
  std::optional<ViewAngles> asked_view;
  if (!o.view.empty()) asked_view = parse_view(o.view);
  Model model = Model::load(o.model);
  // The hatching motif, refused here like every other bad input.
  LSystem motif;
  HatchParams hatch;
  if (!o.hatch.empty()) {
    char problem[256];
    LSystemError e = builtin_lsystem(o.hatch.c_str(), motif);
    if (e.code == LSystemErrorCode::unknown_motif)
      throw CommandError("--hatch: '" + o.hatch + "' is not a builtin motif (meander, dragon, hilbert, gosper, sierpinski, koch)");
    if (!e) e = motif.check(o.hatch_order, max_hatch_commands);
    if (e) throw CommandError("--hatch: " + o.hatch + ": " + describe(e, problem, sizeof problem));
    if (o.hatch_count < 1 || o.hatch_count > 100000) throw CommandError("--hatch-count: must be in 1..100000");
    fx fraction;
    if (!parse_decimal(o.hatch_size, fraction) || fraction.raw <= 0 || fraction > fx::from_int(4))
      throw CommandError("--hatch-size: a fraction of the object's size in (0, 4], got '" + o.hatch_size + "'");
    const Box b = model.field().bounds();
    hatch.motif_size = fraction * fmax(fmax(b.hi.x - b.lo.x, b.hi.y - b.lo.y), b.hi.z - b.lo.z);
    hatch.order = o.hatch_order;
    hatch.count = o.hatch_count;
    hatch.seed = o.hatch_seed;
    // The look of furrow hatch's defaults (--color 2b2f3a --width 0.6,2.2 --tone width): the
    // kiosk's hatching is the same picture (tests/test_cli.cpp compares the two).
    hatch.style.color = 0xff2b2f3au;
    hatch.style.min_width = fx::ratio(6, 10);
    hatch.style.max_width = fx::ratio(22, 10);
    hatch.tone = ToneMode::width;
  }
  std::optional<hal::Recording> recording;
  std::string pen_spec;
  bool device = false;  // a tablet, whose input never ends (a recording's does)
  if (!o.replay.empty()) {
    recording = load_recording_file(o.replay);
  } else if (o.demo || (o.pen.empty() && !pen_settings.input && o.exit_when_done)) {
    recording = embedded_demo();
  } else {
    pen_spec = o.pen.empty() ? pen_settings.input.value_or("auto") : o.pen;
    const std::string kind = pen_spec.substr(0, pen_spec.find(':'));
    device = kind == "auto" || kind == "evdev" || kind == "hidapi" || kind == "libusb";
    if (!device) {
      // A tablet may be plugged in later, but a bad recording or a misspelt spec stays bad:
      // refuse it now instead of retrying for ever.
      std::string pen_error;
      if (!hal::open_pen_source(pen_spec, hal::SourceOptions{}, pen_error))
        throw CommandError((o.pen.empty() ? config + ": input: " : std::string("--input: ")) + pen_error);
    }
  }

  DisplayOptions display_options;
  display_options.fullscreen = !window.has_value();
  const Size window_size = window ? *window : size ? *size : default_size;
  display_options.window_width = window_size.width;
  display_options.window_height = window_size.height;
  display_options.full_frame_upload = o.full_frame_upload;
  std::unique_ptr<Display> display = Display::open(display_options, error);
  if (!display) throw CommandError(error);
  const bool headless = display->headless();
  // A visitor must not be able to quit a full-screen kiosk; signals always work.
  const bool user_may_quit = !headless && window.has_value();

  Size frame = window_size;
  if (size) {
    frame = *size;
  } else if (!headless) {
    frame = {std::clamp(display->output_width(), min_side, max_side),
             std::clamp(display->output_height(), min_side, max_side)};
    if (int64_t(frame.width) * frame.height > max_pixels) frame = default_size;
  }
  const ViewAngles view = asked_view ? *asked_view : model.preferred_view();
  Session session(std::move(model), frame, view);
  Canvas& canvas = session.canvas();
  if (!display->create_frame(frame.width, frame.height, error)) throw CommandError(error);

  // The background renders on worker threads; with a display, finished rows appear as they
  // come and the window stays responsive.
  bool stop = false;
  {
    BackgroundJob job(canvas, o.threads);
    std::vector<Rect> rows;
    while (!job.done()) {
      if (quit_requested() || display->poll_events(user_may_quit) == DisplayEvent::quit) {
        job.cancel();
        stop = true;
        break;
      }
      if (headless) {
        sleep_ms(5);
        continue;
      }
      rows.clear();
      job.take_finished(rows);
      for (const Rect& r : rows) display->upload_rows(canvas.surface().background.data(), r.y0, r.y1);
      if (display->needs_present()) {
        display->present();
      } else {
        display->wait(10);
      }
    }
    if (!job.wait()) stop = true;
  }
  if (stop) return;
  display->upload(canvas.framebuffer(), canvas.dirty());
  if (!headless) display->present();
  const DisplayStats before_drawing = display->stats();

  // Hatching, when asked: one frame's budget of turtle steps per loop, so the pen and the
  // display stay responsive; a visitor's first stroke on a live tablet stops it.
  std::unique_ptr<HatchPainter> painter;
  if (!o.hatch.empty()) {
    const Camera& cam = session.camera();
    const Box b = session.model().field().bounds();
    hatch.turtle.max_substep = fmax(cam.pixel_size_at(dot(b.center() - cam.eye(), cam.forward())) * 3 / 2, fx::ratio(1, 2048));
    painter = std::make_unique<HatchPainter>(canvas, motif, hatch);
  }
  const bool painting_stops_for_visitors = !pen_spec.empty();

  // Input. Headless, a recording is replayed against a simulated frame clock: as fast as the
  // machine goes, with uploads batched per frame as a real display would batch them.
  std::unique_ptr<StrokeFeeder> feeder;
  const bool replaying = recording.has_value();
  const bool simulated_clock = headless && replaying;
  if (recording) feeder = std::make_unique<StrokeFeeder>(hal::make_replay_source(std::move(*recording), hal::ReplayPace::realtime), frame);
  std::string last_pen_error;
  int64_t next_pen_attempt = 0;
  const auto open_pen = [&](int64_t now) {
    next_pen_attempt = now + 2000000;
    hal::SourceOptions source_options;
    std::string pen_error;
    std::unique_ptr<hal::PenSource> source =
        hal::settings::open_source(pen_spec, pen_settings, hal::input::DeviceOptions{}, source_options, pen_error);
    if (!source) {
      if (pen_error != last_pen_error) std::fprintf(stderr, "furrow: pen: %s (retrying)\n", pen_error.c_str());
      last_pen_error = pen_error;
      return;
    }
    last_pen_error.clear();
    feeder = std::make_unique<StrokeFeeder>(std::move(source), frame);
  };

  const int64_t frame_us = 1000000 / display->refresh_hz();
  int64_t simulated_now = 0, simulated_step = frame_us;
  bool replay_finished = false;
  bool pen_waiting = false;
  uint64_t loops = 0;
  while (!quit_requested()) {
    // Headless there is no window system to listen to; look now and then for form's sake.
    if (!headless || (loops++ & 63) == 0) {
      if (display->poll_events(user_may_quit) == DisplayEvent::quit) break;
    }
    if (display->take_reset()) display->upload_all(canvas.framebuffer());
    int64_t now = monotonic_us();
    if (simulated_clock) now = simulated_now += simulated_step;
    if (!feeder && !pen_spec.empty() && now >= next_pen_attempt) open_pen(now);

    bool idle = true;
    if (feeder && !replay_finished) {
      const uint64_t before = feeder->samples_read();
      const hal::SourceState state = feeder->pump(canvas, now);
      idle = feeder->samples_read() == before;
      if (state == hal::SourceState::finished) {
        feeder->finish(canvas);
        replay_finished = true;
      } else if (state == hal::SourceState::disconnected) {
        feeder->finish(canvas);  // the stroke in progress is kept; the source waits for the device
      }
      // One line in the journal each time the tablet goes away or comes (back).
      const bool waiting = state == hal::SourceState::disconnected;
      if (!replaying && waiting != pen_waiting) {
        if (waiting) std::fprintf(stderr, "furrow: pen: waiting for a tablet (%s)\n", feeder->source().error().c_str());
        else std::fprintf(stderr, "furrow: pen: %s\n", feeder->source().info().name.c_str());
        pen_waiting = waiting;
      } else if (state == hal::SourceState::failed) {
        feeder->finish(canvas);
        if (replaying) throw CommandError(feeder->source().error());
        std::fprintf(stderr, "furrow: pen: %s (reopening)\n", feeder->source().error().c_str());
        feeder.reset();
        next_pen_attempt = now + 2000000;
      }
    }
    if (painter && !painter->finished()) {
      if (painting_stops_for_visitors && feeder && feeder->strokes() > 0) {
        painter->cancel();
      } else {
        painter->run(HatchPainter::frame_budget);
        idle = false;
      }
    }
    const bool painting = painter && !painter->finished();
    // Skip quiet stretches of a recording quickly; go back to frame steps once samples come.
    if (simulated_clock) simulated_step = idle ? std::min<int64_t>(simulated_step * 2, 1000000) : frame_us;

    display->upload(canvas.framebuffer(), canvas.dirty());
    if (!headless && display->needs_present()) display->present();
    // Done: the recording has played and the hatching is painted (with a tablet, whose input
    // never ends: the hatching is painted).
    if (o.exit_when_done && !painting && (replay_finished || (device && painter))) break;
    if (painting) {
      // The next increment comes with the next frame.
    } else if (!headless && !display->needs_present()) {
      display->wait(feeder && !replay_finished ? 4 : 50, feeder ? feeder->source().poll_fd() : -1);
    } else if (headless && !simulated_clock) {
      sleep_ms(feeder ? 4 : 50);
    }
  }

  // Quitting mid-stroke keeps what was drawn.
  if (feeder) feeder->finish(canvas);
  display->upload(canvas.framebuffer(), canvas.dirty());
  if (!headless) display->present();

  if (headless || !o.snapshot.empty()) {
    const std::string path = o.snapshot.empty() ? default_snapshot_path() : o.snapshot;
    if (!write_png(path, canvas.framebuffer(), canvas.width(), canvas.height(), error)) throw CommandError(error);
    std::printf("snapshot: %s\n", path.c_str());
    std::printf("hash: %s\n", hash_hex(frame_hash(canvas.framebuffer(), canvas.width(), canvas.height())).c_str());
  }
  if (o.stats) {
    print_stats(*display, minus(display->stats(), before_drawing), feeder.get());
    std::vector<uint32_t> shown;
    if (headless && display->read_back(shown, error)) {
      const bool same = std::equal(shown.begin(), shown.end(), canvas.framebuffer());
      std::printf("stats: displayed frame %s the canvas framebuffer\n", same ? "matches" : "DIFFERS FROM");
    }
  }
  if (painter && o.stats) {
    const HatchProgress& pr = painter->progress();
    std::printf("stats: hatching %s: %d motifs painted, %d skipped, %llu turtle steps%s\n", o.hatch.c_str(), pr.motifs_done,
                pr.motifs_skipped, static_cast<unsigned long long>(pr.turtle_steps),
                pr.motifs_done + pr.motifs_skipped < o.hatch_count ? " (stopped)" : "");
  }
  std::fflush(stdout);
}

}  // namespace

void add_kiosk_command(CLI::App& app) {
  auto options = std::make_shared<KioskOptions>();
  CLI::App* cmd = app.add_subcommand(
      "kiosk", "Run the installation: the object full screen, painted with the pen (or a recording).");
  cmd->add_option("-m,--model", options->model, "builtin:head, builtin:seashell, builtin:sphere, builtin:torus, builtin:csg, FILE.fvol, or a point file (.off .obj .xyz .pwn .ply: built once, then cached)")
      ->type_name("SPEC")
      ->capture_default_str();
  cmd->add_option("--view", options->view, "Camera yaw and pitch in degrees, decimals allowed (default: the model's own, 30,20 for the analytic objects, -60,10 for the head)")
      ->type_name("YAW,PITCH");
  cmd->add_option("--size", options->size, "Canvas size (default: the screen's; headless: 1280x800)")->type_name("WxH");
  cmd->add_option("--windowed", options->windowed, "Open a window this size instead of full screen (Esc quits)")
      ->type_name("WxH");
  auto* replay = cmd->add_option("--replay", options->replay, "Draw a pen recording (.fpen) instead of the pen")->type_name("FILE");
  auto* pen = cmd->add_option("--pen,--input", options->pen, std::string("Pen source (default: auto): ") + hal::pen_source_spec_help)
                  ->type_name("SPEC");
  auto* demo = cmd->add_flag("--demo", options->demo, "Draw the bundled demo recording");
  replay->excludes(pen)->excludes(demo);
  pen->excludes(demo);
  cmd->add_option("--config", options->config,
                  "Pen settings file (default: $XDG_CONFIG_HOME/furrow/furrow.conf, else /etc/furrow/furrow.conf; "
                  "docs/INPUT.md)")
      ->type_name("FILE");
  add_pen_setting_options(cmd, options->pen_settings);
  auto* hatch = cmd->add_option("--hatch", options->hatch,
                                "Paint this builtin motif (meander, dragon, hilbert, gosper, sierpinski, koch) over the object "
                                "after it appears, a frame at a time; a visitor's first stroke stops it")
                    ->type_name("MOTIF");
  cmd->add_option("--hatch-order", options->hatch_order, "L-system order of the --hatch motif")->capture_default_str()->needs(hatch);
  cmd->add_option("--hatch-count", options->hatch_count, "How many --hatch motifs")->capture_default_str()->needs(hatch);
  cmd->add_option("--hatch-size", options->hatch_size, "Motif size as a fraction of the object's larger side")
      ->capture_default_str()
      ->needs(hatch);
  cmd->add_option("--hatch-seed", options->hatch_seed, "Seed of the motifs' quasi-random start points")->capture_default_str()->needs(hatch);
  cmd->add_flag("--exit-when-done", options->exit_when_done,
                "Quit when the recording has played (with no input given: plays the bundled demo)");
  cmd->add_option("--snapshot", options->snapshot,
                  "Save the last frame as PNG here on exit (headless default: $XDG_RUNTIME_DIR or /tmp, "
                  "furrow-kiosk.png)")
      ->type_name("FILE");
  cmd->add_flag("--stats", options->stats, "Print upload and frame counters at exit");
  cmd->add_flag("--full-frame-upload", options->full_frame_upload,
                "Upload the whole frame whenever anything changed (for comparison with dirty rectangles)");
  cmd->add_option("--threads", options->threads, "Background threads; 0: one per core")
      ->type_name("N")
      ->check(CLI::Range(0, 256).description(""))
      ->capture_default_str();
  cmd->footer(
      "The video driver is SDL's (SDL_VIDEODRIVER). On the offscreen or dummy driver, or with no DISPLAY or\n"
      "WAYLAND_DISPLAY, the kiosk runs headless: recordings replay as fast as possible and the final frame is\n"
      "saved as PNG; its path and hash are printed. Full screen ignores Esc and the close button; SIGINT and\n"
      "SIGTERM quit cleanly.");
  cmd->callback([options] { run_kiosk(*options); });
}

}  // namespace furrow::host
