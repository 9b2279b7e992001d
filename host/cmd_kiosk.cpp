// furrow kiosk: the installation itself. A full-screen view of the object that visitors paint on.
//
// The command gathers and checks its inputs before anything opens on screen, prepares the
// display and the scene, runs the loop (host/kiosk/kiosk_loop.hpp) and reports.

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "files/files.hpp"
#include "gesture/gesture.hpp"
#include "hal/input/input.hpp"
#include "hal/settings/settings.hpp"
#include "host/brushes.hpp"
#include "host/commands.hpp"
#include "host/display/display.hpp"
#include "host/hatch_options.hpp"
#include "host/kiosk/gallery.hpp"
#include "host/kiosk/attract.hpp"
#include "host/kiosk/journal.hpp"
#include "host/kiosk/kiosk_loop.hpp"
#include "host/kiosk/kiosk_report.hpp"
#include "host/kiosk/model_thumbnail.hpp"
#include "host/kiosk/pen_connection.hpp"
#include "host/kiosk/visit_archive.hpp"
#include "host/model.hpp"
#include "host/motif_file.hpp"
#include "host/pen_options.hpp"
#include "host/platform.hpp"
#include "host/recordings.hpp"
#include "host/scene_options.hpp"
#include "host/session.hpp"
#include "host/values.hpp"

namespace furrow::host {

namespace {

struct KioskOptions {
  std::string model = default_model_spec;
  bool model_given = false;  // --model over the settings' models
  std::string view;  // empty: the model's preferred view
  std::string size;
  std::string windowed;
  std::string replay;
  std::string pen;
  std::string config;
  std::map<std::string, std::string> pen_settings;  // --pressure-curve and the rest, by key
  std::string pad_actions;
  bool demo = false;
  std::string brush = "plain";
  // Motif hatching painted over the object after it appears, a frame's budget at a time.
  HatchOptionText hatch{HatchOptionNames::kiosk, ""};
  bool exit_when_done = false;
  std::string snapshot;
  bool stats = false;
  bool full_frame_upload = false;
  std::string present = "auto";
  int threads = 0;
  std::string journal;  // empty: the default (choose_journal); "none": none
  bool log_journal = false;
  std::string gallery;          // empty: the settings', else the default (choose_gallery); "none": none
  std::string record_sessions;  // a folder for each visitor's input, or ""
  uint64_t stall_after_turns = 0;
};

// What the kiosk runs on, read and checked before anything opens on screen.
struct KioskInputs {
  std::string config;  // the settings file read, or ""
  hal::settings::PenSettings pen_settings;
  hal::settings::KioskSettings kiosk_settings;
  std::optional<Size> size, window;
  std::optional<ViewAngles> view;
  std::optional<Model> model;      // the first model,
  std::vector<Model> more_models;  // and the others the settings list
  std::vector<std::string> model_specs;
  std::optional<Motif> motif;  // hatching, when asked
  HatchParams hatch;
  std::string replay;  // a recording file to replay,
  bool demo = false;   // or the bundled demo; otherwise the pen source below
  hal::input::SourceSpec pen;
  gesture::PadActions pad_actions;
  std::string journal;          // the journal to restore and append to, or ""
  bool journal_given = false;   // named on the command line: failing to keep it is an error
  std::string gallery;          // the visitors' gallery, or ""
  bool gallery_default = false; // the state folder's: kept only for a tablet on a screen
  GalleryQuota quota;
  BrushKind brush = BrushKind::plain;
  std::vector<std::string> attract_recordings;  // the attract-folder's, checked; none: the demo
};

// Pen settings: the configuration file, then the command line over it.
void read_pen_settings(const KioskOptions& o, KioskInputs& in) {
  std::string error;
  in.config = o.config.empty() ? hal::settings::default_config_file() : o.config;
  if (!in.config.empty() && !hal::settings::load_file(in.config, in.pen_settings, in.kiosk_settings, error)) throw CommandError(error);
  hal::settings::PenSettings given;
  if (!hal::settings::from_options(o.pen_settings, given, error)) throw CommandError(error, 2);  // a malformed option value
  in.pen_settings.merge(given);
}

// A recording to replay, or the pen source to read. A tablet may be plugged in later, but a
// misspelt spec or a bad recording stays bad: both are refused now instead of retried for ever.
void choose_pen_input(const KioskOptions& o, KioskInputs& in) {
  if (!o.replay.empty()) {
    check_recording_file(o.replay);
    in.replay = o.replay;
    return;
  }
  if (o.demo || (o.pen.empty() && !in.pen_settings.input && o.exit_when_done)) {
    in.demo = true;
    return;
  }
  const bool from_config = o.pen.empty() && in.pen_settings.input;
  const std::string spec = !o.pen.empty() ? o.pen : in.pen_settings.input.value_or("auto");
  const std::string where = from_config ? in.config + ": input: " : std::string("--input: ");
  std::string error;
  if (!hal::input::parse_source_spec(spec, in.pen, error)) throw CommandError(where + error, from_config ? 1 : 2);
  if (!in.pen.is_device() &&
      !hal::input::open_source(in.pen, hal::input::DeviceOptions{}, hal::ReplayOptions{}, error))
    throw CommandError(where + error);
}

// The journal: the one asked for, or the state folder's for a tablet's kiosk on a screen (the
// installation). A recording replays the same picture anyway, and a headless kiosk is a test or
// a benchmark: by default they keep none.
void choose_journal(const KioskOptions& o, KioskInputs& in) {
  if (o.journal == "none") return;
  in.journal_given = !o.journal.empty();
  in.journal = in.journal_given ? o.journal : in.replay.empty() && !in.demo && in.pen.is_device() ? default_journal_path() : "";
  std::string error;
  if (in.journal_given && !files::check_outputs({o.model, o.replay, o.config}, {in.journal}, error))
    throw CommandError("--journal: " + error);
}

// The gallery: --gallery, else the settings' gallery key, else the state folder's for a tablet's
// kiosk (kept when it is on a screen, as the journal is). "none" keeps none.
void choose_gallery(const KioskOptions& o, KioskInputs& in) {
  const hal::settings::KioskSettings& k = in.kiosk_settings;
  const std::string asked = !o.gallery.empty() ? o.gallery : k.gallery.value_or("");
  if (k.gallery_keep_sessions) in.quota.keep_sessions = *k.gallery_keep_sessions;
  if (k.gallery_max_mb) in.quota.max_bytes = *k.gallery_max_mb << 20;
  if (asked == "none") return;
  in.gallery_default = asked.empty();
  in.gallery = !asked.empty() ? asked : in.replay.empty() && !in.demo && in.pen.is_device() ? default_gallery_folder() : "";
}

// The models: --model, else the settings' list (a model that does not load is named and left
// out; none loading is an error), else the default.
void choose_models(const KioskOptions& o, KioskInputs& in) {
  const std::optional<std::vector<std::string>>& listed = in.kiosk_settings.models;
  if (o.model_given || !listed) {
    in.model = Model::load(o.model);
    in.model_specs = {o.model};
    return;
  }
  std::vector<std::string> failed;
  for (const std::string& spec : *listed) {
    try {
      Model m = Model::load(spec);
      if (in.model) in.more_models.push_back(std::move(m));
      else in.model = std::move(m);
      in.model_specs.push_back(spec);
    } catch (const CommandError& e) {
      failed.push_back(e.what());
    }
  }
  const std::string where = files::printable(in.config) + ": models: ";
  if (!in.model) throw CommandError(where + "none of the listed models loads (" + failed.front() + ")");
  for (const std::string& f : failed) std::fprintf(stderr, "furrow: %s%s (left out)\n", where.c_str(), f.c_str());
}

// What the frame controls do: --pad-actions, else the settings' pad-actions (named with its file
// and line when it is wrong).
void choose_pad_actions(const KioskOptions& o, KioskInputs& in) {
  std::string error;
  const hal::settings::KioskSettings& k = in.kiosk_settings;
  if (!o.pad_actions.empty() || !k.pad_actions) {
    if (!gesture::PadActions::parse(o.pad_actions, in.pad_actions, error)) throw CommandError("--pad-actions: " + error, 2);
  } else if (!gesture::PadActions::parse(*k.pad_actions, in.pad_actions, error)) {
    throw CommandError(files::printable(in.config) + ":" + std::to_string(k.pad_actions_line) + ": pad-actions: " + error);
  }
}

KioskInputs gather_inputs(const KioskOptions& o) {
  KioskInputs in;
  std::string error;
  if (!o.snapshot.empty() && !files::check_outputs({o.model, o.replay, o.config, o.journal}, {o.snapshot}, error))
    throw CommandError(error);
  read_pen_settings(o, in);
  choose_pad_actions(o, in);
  if (!o.size.empty()) in.size = parse_size(o.size);
  if (!o.windowed.empty()) in.window = parse_size(o.windowed, "--windowed");
  if (!o.view.empty()) in.view = parse_view(o.view);
  in.brush = parse_brush(o.brush);
  choose_models(o, in);
  if (!o.hatch.motif.empty()) {
    try {
      in.motif = load_motif(o.hatch.motif, false);
      check_motif_order(*in.motif, with_motif_look(o.hatch).order);
    } catch (const CommandError& e) {
      throw CommandError(std::string("--hatch: ") + e.what(), e.code);
    }
    in.hatch = resolve_hatch_params(o.hatch, *in.model);
  }
  choose_pen_input(o, in);
  choose_journal(o, in);
  choose_gallery(o, in);
  // Asked for on the command line: a folder that cannot be made is refused before the visitors come.
  if (!o.record_sessions.empty() && !files::make_folders(o.record_sessions, 0755, error))
    throw CommandError("--record-sessions: " + error);
  in.attract_recordings = checked_attract_recordings(in.kiosk_settings.attract_folder.value_or(""));
  return in;
}

std::unique_ptr<Display> open_display(const KioskOptions& o, const KioskInputs& in) {
  DisplayOptions d;
  d.fullscreen = !in.window.has_value();
  const Size window = in.window ? *in.window : in.size ? *in.size : default_size;
  d.window_width = window.width;
  d.window_height = window.height;
  d.full_frame_upload = o.full_frame_upload;
  d.present = o.present == "texture" ? PresentPath::texture : o.present == "surface" ? PresentPath::surface : PresentPath::automatic;
  std::string error;
  std::unique_ptr<Display> display = Display::open(d, error);
  if (!display) throw CommandError(error);
  return display;
}

// The canvas: the asked size, else the screen's (the window's when windowed or headless).
Size frame_size(const Display& display, const KioskInputs& in) {
  if (in.size) return *in.size;
  const Size window = in.window ? *in.window : default_size;
  if (display.headless()) return window;
  Size frame{std::clamp(display.output_width(), min_side, max_side), std::clamp(display.output_height(), min_side, max_side)};
  if (int64_t(frame.width) * frame.height > max_pixels) frame = default_size;
  return frame;
}

// A recording plays at its recorded pace (on a live display with pauses cut short); a tablet is
// opened by the loop, and waited for while it is missing.
// A recording is smoothed with the pen settings' filters, as a tablet is.
PenConnection open_pen(const KioskInputs& in, bool headless, Size frame, FeederOptions drawing) {
  if (!in.replay.empty() || in.demo) {
    hal::ReplayOptions options;
    options.pace = hal::ReplayPace::realtime;
    options.max_pause_us = headless ? 0 : live_replay_max_pause_us;
    drawing.filters = hal::settings::filters(in.pen_settings);
    return PenConnection(in.demo ? open_embedded_demo(options) : open_recording(in.replay, options, true), frame,
                         std::move(drawing));
  }
  return PenConnection(in.pen, in.pen_settings, frame, std::move(drawing));
}

// The journal of this scene, or none: a journal named on the command line must open; the
// default one is kept when it can be (the kiosk draws on without, saying so once).
std::unique_ptr<Journal> open_journal(const KioskOptions& o, const KioskInputs& in, const Display& display, Size frame,
                                      ViewAngles view) {
  if (in.journal.empty() || (!in.journal_given && display.headless())) return nullptr;
  std::string error;
  if (!in.journal_given && !files::make_folders(files::folder_of(in.journal), 0700, error)) {
    std::fprintf(stderr, "furrow: journal: %s (drawing without one)\n", error.c_str());
    return nullptr;
  }
  std::string models;
  for (const std::string& spec : in.model_specs) models += (models.empty() ? "" : ",") + spec;
  const JournalScene scene{models, frame, view};
  std::unique_ptr<Journal> journal = Journal::open(in.journal, scene, error);
  if (!journal && in.journal_given) throw CommandError("--journal: " + error);
  if (!journal) std::fprintf(stderr, "furrow: journal: %s (drawing without one)\n", error.c_str());
  if (journal && o.log_journal) journal->log_commits();
  return journal;
}

void report(const KioskOptions& o, const KioskInputs& in, Display& display, const KioskLoop& loop,
            const PenConnection& pen, const Canvas& canvas, const VisitorTools* tools) {
  if (display.headless() || !o.snapshot.empty())
    save_snapshot(o.snapshot.empty() ? default_snapshot_path() : o.snapshot, canvas);
  if (o.stats) {
    print_kiosk_stats(display, loop.drawing_stats(), pen.feeder());
    print_display_check(display, canvas);
    if (tools) print_drawing_stats(*tools);
    if (loop.painter()) print_hatching_stats(*loop.painter(), in.hatch.count, in.motif->name);
  }
  std::fflush(stdout);
}

// The visitor's tools, on a screen where the strip fits (not on a small development canvas).
std::unique_ptr<VisitorTools> open_tools(Session& session, Size frame, const Display& display, const KioskInputs& in) {
  ToolsSetup setup;
  setup.strip.dpi = display.dpi(fallback_dpi);
  setup.strip.left_handed = in.pen_settings.left_handed.value_or(false);
  const hal::settings::KioskSettings& k = in.kiosk_settings;
  if (k.palette) setup.strip.palette = *k.palette;
  const std::string side = k.tool_strip_side.value_or("auto");
  setup.strip.side = side == "left" ? StripSide::left : side == "right" ? StripSide::right : side == "top" ? StripSide::top
                     : side == "bottom"                                               ? StripSide::bottom
                                                                                      : StripSide::automatic;
  setup.barrel = k.barrel_button.value_or("undo") == "turn" ? BarrelAction::turn : BarrelAction::undo;
  setup.first_brush = in.brush;
  setup.strip.models = int(session.models());
  std::unique_ptr<VisitorTools> tools;
  try {
    tools = std::make_unique<VisitorTools>(session.canvas(), frame, setup);
  } catch (const CommandError&) {
    return nullptr;
  }
  if (session.models() > 1)
    for (size_t i = 0; i < session.models(); ++i)
      tools->set_model_picture(int(i), model_thumbnail(session.model(i), session.view_of(i), tools->strip().target_px()));
  return tools;
}

// The journal's drawing back: with the tools, every model's history rebuilt and the model and
// view it ended on shown again; without, the strokes laid on the canvas.
void restore_drawing(Journal& journal, KioskLoop& loop, VisitorTools* tools, Canvas& canvas) {
  if (!tools) {
    Visit visit;
    restore_journal(journal, visit);
    visit.history().lay_ink(canvas);
    return;
  }
  restore_journal(journal, tools->visit());
  const Visit& visit = tools->visit();
  const bool switched = visit.model() != 0;
  if (switched && !loop.switch_model(visit.model())) return;
  if (visit.view()) loop.show_view(*visit.view());
  else if (!switched) tools->history().lay_ink(canvas);
  tools->changed();
}

// What is kept of each visitor, heard at each idle reset.
VisitArchiveSetup archive_setup(const KioskOptions& o, const KioskInputs& in, const Display& display,
                                std::unique_ptr<Gallery>& gallery, Journal* journal) {
  VisitArchiveSetup a;
  if (!in.gallery.empty() && !(in.gallery_default && display.headless())) gallery = std::make_unique<Gallery>(in.gallery, in.quota);
  a.gallery = gallery.get();
  a.record_folder = o.record_sessions;
  a.journal = journal;
  a.dpi = display.dpi(fallback_dpi);
  return a;
}

// Attract mode draws as the visitor's pen would (its brush and filters) and at the pace a
// recording replays at on this display.
std::unique_ptr<AttractMode> open_attract(const KioskInputs& in, Session& session, Size frame, FeederOptions drawing,
                                          bool headless) {
  const bool hatch = in.motif.has_value();
  AttractSetup setup = attract_setup(in.attract_recordings, hatch ? &*in.motif : nullptr, hatch ? &in.hatch : nullptr,
                                     session.model(), session.camera());
  setup.max_pause_us = headless ? 0 : live_replay_max_pause_us;
  setup.rounds_per_start = headless ? 1 : 0;
  drawing.filters = hal::settings::filters(in.pen_settings);
  setup.drawing = std::move(drawing);
  return std::make_unique<AttractMode>(session.canvas(), frame, std::move(setup));
}

void run_kiosk(const KioskOptions& o) {
  install_quit_signal_handlers();
  KioskInputs in = gather_inputs(o);
  std::unique_ptr<Display> display = open_display(o, in);
  const Size frame = frame_size(*display, in);
  const ViewAngles view = in.view ? *in.view : in.model->preferred_view();
  Session session(std::move(*in.model), frame, view, kiosk_canvas_limits());
  for (Model& m : in.more_models) {
    const ViewAngles v = in.view ? *in.view : m.preferred_view();
    session.add_model(std::move(m), v);
  }
  std::string error;
  if (!display->create_frame(frame.width, frame.height, error)) throw CommandError(error);
  const BrushSetup brush = make_brush(in.brush, session.model().field(), session.camera());
  FeederOptions drawing;
  drawing.brush = brush.brush;
  drawing.spacing = brush.spacing;
  drawing.max_stroke_points = kiosk_stroke_points;
  const std::unique_ptr<VisitorTools> tools = open_tools(session, frame, *display, in);
  // The strokes have one owner: the tools' history, or without tools the feeder, to the same bound.
  drawing.kept_strokes_budget_bytes = tools ? 0 : visit_drawing_budget_bytes;
  if (tools) drawing.hooks = tools->feeder_hooks();
  const std::unique_ptr<StampPainter> stamps = tools ? std::make_unique<StampPainter>(session.canvas(), session.model(), *tools) : nullptr;
  drawing.pad_actions = in.pad_actions;
  drawing.calibration = in.pen_settings.calibration;
  std::unique_ptr<Journal> journal = open_journal(o, in, *display, frame, view);
  std::unique_ptr<Gallery> gallery;
  const KioskLoop* running = nullptr;
  VisitArchive archive(session.canvas(), [&running] { return running ? running->strokes() : StrokeList{}; },
                       archive_setup(o, in, *display, gallery, journal.get()));
  // Attract mode's pen is not a visitor's: it draws as theirs would but is kept by nothing.
  const std::unique_ptr<AttractMode> attract = open_attract(in, session, frame, drawing, display->headless());
  drawing.sample_read = archive.sample_tap();
  PenConnection pen = open_pen(in, display->headless(), frame, drawing);
  KioskLoopOptions options;
  options.threads = o.threads;
  options.exit_when_done = o.exit_when_done;
  if (in.kiosk_settings.idle_timeout_us) options.idle_timeout_us = *in.kiosk_settings.idle_timeout_us;
  // A visitor must not be able to quit a full-screen kiosk; signals always work.
  options.user_may_quit = !display->headless() && in.window.has_value();
  options.tools = tools.get();
  options.stamps = stamps.get();
  options.attract = attract.get();
  options.stall_after_turns = o.stall_after_turns;
  options.idle_listener = &archive;
  if (journal && tools) tools->set_action_sink([&journal](const VisitAction& a) { journal->append_action(a); });
  else if (journal) pen.on_stroke_end([&journal](const Stroke& s) { journal->append_stroke(s); });
  KioskLoop loop(*display, session, pen, options);
  running = &loop;
  if (tools) {
    tools->set_turn_target(&loop.turner());
    tools->set_model_target(&loop);
  }
  if (!loop.show_background()) return;
  if (journal) restore_drawing(*journal, loop, tools.get(), session.canvas());
  if (in.motif) loop.start_hatching(*in.motif, in.hatch);
  loop.run();
  loop.finish();
  archive.finish();
  if (journal) journal->flush();
  report(o, in, *display, loop, pen, session.canvas(), tools.get());
  if (journal && o.stats) print_journal_stats(*journal);
}

}  // namespace

void add_kiosk_command(CLI::App& app) {
  auto options = std::make_shared<KioskOptions>();
  CLI::App* cmd = app.add_subcommand(
      "kiosk", "Run the installation: the object full screen, painted with the pen (or a recording).");
  CLI::Option* model = add_model_option(cmd, options->model)->capture_default_str();
  add_view_option(cmd, options->view);
  add_size_option(cmd, options->size, "Canvas size (default: the screen's; headless: " + format_size(default_size) + ")");
  cmd->add_option("--windowed", options->windowed, "Open a window this size instead of full screen (Esc quits)")
      ->type_name("WxH");
  auto* replay = cmd->add_option("--replay", options->replay, "Draw a pen recording (.fpen) instead of the pen")->type_name("FILE");
  auto* pen = cmd->add_option("--pen,--input", options->pen, std::string("Pen source (default: auto): ") + hal::input::source_spec_help)
                  ->type_name("SPEC");
  auto* demo = cmd->add_flag("--demo", options->demo, "Draw the bundled demo recording");
  replay->excludes(pen)->excludes(demo);
  pen->excludes(demo);
  cmd->add_option("--config", options->config,
                  "Pen settings file (default: $XDG_CONFIG_HOME/furrow/furrow.conf, else /etc/furrow/furrow.conf; "
                  "docs/INPUT.md)")
      ->type_name("FILE");
  add_pen_setting_options(cmd, options->pen_settings, true);
  cmd->add_option("--pad-actions", options->pad_actions,
                  "What the tablet's frame controls do: CONTROL=ACTION,... with CONTROL button:N, key:0xUSAGE, "
                  "dial:N+, dial:N- or strip:N and ACTION clear (the ink goes), undo, redo or none (docs/INPUT.md)")
      ->type_name("BINDINGS");
  cmd->add_option("--brush", options->brush, "What strokes are drawn with: " + brush_list())
      ->type_name("NAME")
      ->capture_default_str();
  add_hatch_options(cmd, options->hatch);
  cmd->add_flag("--exit-when-done", options->exit_when_done,
                "Quit when the recording has played (with no input given: plays the bundled demo)");
  cmd->add_option("--snapshot", options->snapshot,
                  "Save the last frame as PNG here on exit (headless default: $XDG_RUNTIME_DIR or /tmp, "
                  "furrow-kiosk.png)")
      ->type_name("FILE");
  cmd->add_flag("--stats", options->stats, "Print upload and frame counters at exit");
  cmd->add_flag("--full-frame-upload", options->full_frame_upload,
                "Upload the whole frame whenever anything changed (for comparison with dirty rectangles)");
  cmd->add_option("--present", options->present,
                  "How frames reach the screen: auto (the window's surface on a software renderer, else a texture), "
                  "texture, surface")
      ->type_name("MODE")
      ->check(CLI::IsMember({"auto", "texture", "surface"}))
      ->capture_default_str();
  add_threads_option(cmd, options->threads);
  cmd->add_option("--journal", options->journal,
                  "Keep the visitors' finished strokes here and restore them on start, or 'none' (default with a "
                  "tablet on a screen: $XDG_STATE_HOME/furrow/journal, else ~/.local/state/furrow/journal; with a "
                  "recording or headless: none)")
      ->type_name("FILE");
  cmd->add_option("--gallery", options->gallery,
                  "Save each visitor's picture, strokes (SVG) and input here at the idle reset, or 'none' (default: "
                  "the settings' gallery key, else with a tablet on a screen the journal's folder's gallery/; "
                  "docs/KIOSK.md)")
      ->type_name("DIR");
  cmd->add_option("--record-sessions", options->record_sessions,
                  "Write each visitor's pen input here as an .fpen file (replay a day with --replay)")
      ->type_name("DIR");
  // Not in --help: for the tests that kill the kiosk, what it had committed.
  cmd->add_flag("--log-journal", options->log_journal, "Print 'journal: N' after each action is written")->group("");
  // Not in --help: the watchdog's test makes the loop hang as a stuck one would.
  cmd->add_option("--stall-after-turns", options->stall_after_turns, "Hang the main loop after N turns (tests)")
      ->type_name("N")
      ->group("");
  cmd->footer(
      "The video driver is SDL's (SDL_VIDEODRIVER). On the offscreen or dummy driver, or with no DISPLAY or\n"
      "WAYLAND_DISPLAY, the kiosk runs headless: recordings replay as fast as possible and the final frame is\n"
      "saved as PNG; its path and hash are printed. Full screen ignores Esc and the close button; SIGINT and\n"
      "SIGTERM quit cleanly.");
  cmd->callback([options, model] {
    options->model_given = model->count() > 0;
    run_kiosk(*options);
  });
}

}  // namespace furrow::host
