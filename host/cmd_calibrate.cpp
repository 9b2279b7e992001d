// furrow calibrate: the pen display's calibration from taps on targets, written to the
// configuration file as libinput's LIBINPUT_CALIBRATION_MATRIX.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <string>

#include "files/files.hpp"
#include "hal/settings/settings.hpp"
#include "host/calibration.hpp"
#include "host/commands.hpp"

namespace furrow::host {

namespace {

struct CalibrateOptions {
  std::string taps;    // a recorded tap session to replay
  std::string config;  // the configuration file to write the matrix to ("": print only)
};

void print_fit(const CalibrationFit& fit, const CalibrationScreen& screen, size_t taps) {
  std::printf("matrix: %s\n", matrix_text(fit.matrix).c_str());
  std::printf("LIBINPUT_CALIBRATION_MATRIX=\"%s\"\n", matrix_text(fit.matrix).c_str());
  if (screen.width_mm > 0 && screen.height_mm > 0)
    std::printf("residual: %.2f px rms, %.2f px max (%.2f mm rms) over %zu taps\n", fit.rms_px, fit.max_px, fit.rms_mm, taps);
  else
    std::printf("residual: %.2f px rms, %.2f px max over %zu taps (screen size in mm unknown)\n", fit.rms_px, fit.max_px, taps);
}

void run_calibrate(const CalibrateOptions& o) {
  if (o.taps.empty()) throw CommandError("calibrate: --taps FILE is needed (the on-screen targets are not built yet)", 2);
  std::string text, error;
  if (!files::read_file(o.taps, 1 << 20, text, error)) throw CommandError(error);
  TapSession session;
  if (!read_tap_session(text, files::printable(o.taps), session, error)) throw CommandError(error);
  CalibrationFit fit;
  if (!replay_tap_session(session, files::printable(o.taps), fit, error)) throw CommandError(error);
  print_fit(fit, session.screen, fit.residual_px.size());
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
  cmd->add_option("--taps", options->taps, "Replay this recorded tap session (furrow-taps 1 text)")->type_name("FILE");
  cmd->add_option("--config", options->config, "Write the matrix into this configuration file's [pen] section")
      ->type_name("FILE");
  cmd->callback([options] { run_calibrate(*options); });
}

}  // namespace furrow::host
