// furrow calibrate: the pen display's calibration from taps on targets shown on it (or a recorded
// session of them), written to the configuration file as libinput's LIBINPUT_CALIBRATION_MATRIX.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <string>

#include "files/files.hpp"
#include "hal/settings/settings.hpp"
#include "hal/input/input.hpp"
#include "host/calibration.hpp"
#include "host/calibration_screen.hpp"
#include "host/commands.hpp"
#include "host/display/display.hpp"
#include "host/platform.hpp"
#include "host/values.hpp"

namespace furrow::host {

namespace {

struct CalibrateOptions {
  std::string taps;    // a recorded tap session to replay
  std::string config;  // the configuration file to write the matrix to ("": print only)
  std::string input;   // the pen to read (default: the settings' input, else auto)
  std::string windowed;
  std::string record;  // where the live session is kept, to replay it later
  int targets = default_calibration_targets;
};

void print_fit(const CalibrationFit& fit, const CalibrationScreen& screen, size_t taps) {
  std::printf("matrix: %s\n", matrix_text(fit.matrix).c_str());
  std::printf("LIBINPUT_CALIBRATION_MATRIX=\"%s\"\n", matrix_text(fit.matrix).c_str());
  if (screen.width_mm > 0 && screen.height_mm > 0)
    std::printf("residual: %.2f px rms, %.2f px max (%.2f mm rms) over %zu taps\n", fit.rms_px, fit.max_px, fit.rms_mm, taps);
  else
    std::printf("residual: %.2f px rms, %.2f px max over %zu taps (screen size in mm unknown)\n", fit.rms_px, fit.max_px, taps);
}

CalibrationFit replay_session(const std::string& path, TapSession& session) {
  std::string text, error;
  if (!files::read_file(path, 1 << 20, text, error)) throw CommandError(error);
  if (!read_tap_session(text, files::printable(path), session, error)) throw CommandError(error);
  CalibrationFit fit;
  if (!replay_tap_session(session, files::printable(path), fit, error)) throw CommandError(error);
  return fit;
}

// The pen: --input, else the settings file's input, else the first tablet found (waited for).
std::unique_ptr<hal::PenSource> open_pen(const CalibrateOptions& o, const std::string& config) {
  hal::settings::PenSettings settings;
  std::string error;
  if (!config.empty() && !hal::settings::load_file(config, settings, error)) throw CommandError(error);
  const std::string spec = !o.input.empty() ? o.input : settings.input.value_or("auto");
  hal::ReplayOptions replay;  // a recording of taps plays at its pace, as the pen made them
  replay.max_pause_us = 2'000'000;
  std::unique_ptr<hal::PenSource> pen = hal::input::open_source(spec, hal::input::DeviceOptions{}, replay, error);
  if (!pen) throw CommandError((o.input.empty() ? config + ": input: " : std::string("--input: ")) + error);
  return pen;
}

// The targets full screen (or in a window), the pen's taps on them, the fit shown.
CalibrationFit calibrate_live(const CalibrateOptions& o, const std::string& config, TapSession& session) {
  std::unique_ptr<hal::PenSource> pen = open_pen(o, config);
  DisplayOptions d;
  d.fullscreen = o.windowed.empty();
  if (!o.windowed.empty()) {
    const Size w = parse_size(o.windowed, "--windowed");
    d.window_width = w.width, d.window_height = w.height;
  }
  d.title = "Furrow calibration";
  std::string error;
  std::unique_ptr<Display> display = Display::open(d, error);
  if (!display) throw CommandError(error);
  if (!display->create_frame(display->output_width(), display->output_height(), error)) throw CommandError(error);
  const std::string name = o.input.empty() ? std::string("the pen") : files::printable(o.input);
  TargetScreen targets(*display, *pen, name, o.targets);
  session.screen = targets.screen();
  session.targets = o.targets;
  std::printf("tap each target with the pen: %d targets on %dx%d\n", o.targets, session.screen.width, session.screen.height);
  std::fflush(stdout);
  const auto ask = [&](int target, PenTap& tap) {
    if (!targets.ask(target, tap, error)) return false;
    session.taps.push_back(tap);
    return true;
  };
  CalibrationFit fit;
  if (!run_calibration(session.screen, o.targets, ask, fit, error)) throw CommandError(error);
  targets.show_fit(fit, session.taps);
  return fit;
}

void run_calibrate(const CalibrateOptions& o) {
  install_quit_signal_handlers();
  std::string error;
  const std::string config = o.config.empty() ? hal::settings::default_config_file() : o.config;
  if (!o.record.empty() && !files::check_outputs({o.taps, o.input, config}, {o.record}, error)) throw CommandError(error);
  TapSession session;
  const CalibrationFit fit = !o.taps.empty() ? replay_session(o.taps, session) : calibrate_live(o, config, session);
  print_fit(fit, session.screen, fit.residual_px.size());
  if (!o.record.empty()) {
    if (!files::write_file_atomically(o.record, tap_session_text(session), error)) throw CommandError(error);
    std::printf("session kept in %s\n", files::printable(o.record).c_str());
  }
  if (o.config.empty()) return;
  if (!hal::settings::write_key(o.config, "calibration-matrix", matrix_text(fit.matrix), error)) throw CommandError(error);
  std::printf("written to %s\n", files::printable(o.config).c_str());
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto options = std::make_shared<CalibrateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Calibrate a pen display: a least-squares affine fit of the pen's taps on 4 to 9 targets, mis-taps asked "
      "again, written as libinput's LIBINPUT_CALIBRATION_MATRIX (key calibration-matrix of the [pen] section).");
  auto* taps = cmd->add_option("--taps", options->taps, "Replay this recorded tap session (furrow-taps 1 text) instead of the pen")
                  ->type_name("FILE");
  auto* input = cmd->add_option("--input,--pen", options->input,
                                std::string("Pen to read (default: the configuration's input, else auto): ") +
                                    hal::input::source_spec_help)
                    ->type_name("SPEC");
  auto* targets = cmd->add_option("--targets", options->targets, "How many targets to tap")
                      ->check(CLI::Range(min_calibration_targets, max_calibration_targets))
                      ->capture_default_str();
  auto* windowed = cmd->add_option("--windowed", options->windowed, "Show the targets in a window this size, not full screen")
                       ->type_name("WxH");
  taps->excludes(input)->excludes(targets)->excludes(windowed);
  cmd->add_option("--record-taps", options->record, "Keep the session (the taps, in order) here, to replay with --taps")
      ->type_name("FILE");
  cmd->add_option("--config", options->config, "Write the matrix into this configuration file's [pen] section (and read its input)")
      ->type_name("FILE");
  cmd->callback([options] { run_calibrate(*options); });
}

}  // namespace furrow::host
