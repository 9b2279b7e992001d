// Pen-display calibration: taps made through a known transform with pen noise give the
// transform back within half a pixel; a mis-tap is rejected and asked again; the matrix is
// applied in fixed point by calib/ to the same pixels; a recorded tap session replays to the
// same matrix, and a damaged one is refused with its line; `furrow calibrate` shows the targets
// on a (headless) screen and reads the pen's taps on them from the pen source.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "calib/calib.hpp"
#include "hal/replay/replay.hpp"
#include "hal/settings/settings.hpp"
#include "host/calibration.hpp"
#include "tests/support/files.hpp"
#include "tests/support/splitmix64.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

#include "tests/support/cli.hpp"

namespace {

using namespace furrow::host;

// A 24-inch pen display: 1920x1080 on 527x296 mm, a tablet of 0..95440 x 0..53860.
CalibrationScreen display() {
  CalibrationScreen s;
  s.width = 1920;
  s.height = 1080;
  s.width_mm = 527;
  s.height_mm = 296;
  s.area = {0, 0, 95440, 53860};
  return s;
}

// The display's true transform: a little scaled, sheared, turned and shifted.
const std::array<double, 6> truth{1.013, 0.006, -0.011, -0.004, 0.991, 0.017};

// The pen's noise, each axis (a Gaussian's sigma in pixels): with 4 targets and 20 seeds the
// worst error over the targets' rectangle is then about 0.45 px; at twice this noise 0.9 px.
constexpr double pen_noise_px = 0.125;

// Where the pen must touch so that `truth` puts it on `p`, with Gaussian noise of `sigma_px`.
PenTap tap_at(const CalibrationScreen& s, const ScreenPoint& p, int target, double sigma_px, furrow_test::SplitMix64& rng) {
  const double det = truth[0] * truth[4] - truth[1] * truth[3];
  const double gauss = std::sqrt(-2 * std::log(rng.uniform(1e-12, 1))) * std::cos(2 * M_PI * rng.uniform(0, 1));
  const double gauss2 = std::sqrt(-2 * std::log(rng.uniform(1e-12, 1))) * std::cos(2 * M_PI * rng.uniform(0, 1));
  const double sx = (p.x + sigma_px * gauss) / s.width - truth[2], sy = (p.y + sigma_px * gauss2) / s.height - truth[5];
  const double u = (truth[4] * sx - truth[1] * sy) / det, v = (truth[0] * sy - truth[3] * sx) / det;
  return {target, int32_t(std::lround(u * (s.area.x_max - s.area.x_min) + s.area.x_min)),
          int32_t(std::lround(v * (s.area.y_max - s.area.y_min) + s.area.y_min))};
}

// The largest distance, over a grid of the targets' rectangle (a tenth in from each edge),
// between where the fit and the truth put the pen.
double worst_error_px(const CalibrationScreen& s, const std::array<double, 6>& fit) {
  double worst = 0;
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j <= 10; ++j) {
      const int32_t x = s.area.x_min + (s.area.x_max - s.area.x_min) * (1 + i * 8 / 10) / 10;
      const int32_t y = s.area.y_min + (s.area.y_max - s.area.y_min) * (1 + j * 8 / 10) / 10;
      const ScreenPoint a = apply_calibration(fit, s, x, y), b = apply_calibration(truth, s, x, y);
      worst = std::max(worst, std::hypot(a.x - b.x, a.y - b.y));
    }
  return worst;
}

// A session as a pen would tap it live: noise on every tap, target `mis_tap` (if any) first
// tapped 60 px off, each tap recorded as asked.
TapSession make_session(int targets, double sigma_px, int mis_tap, uint64_t seed) {
  TapSession session;
  session.screen = display();
  session.targets = targets;
  furrow_test::SplitMix64 rng{seed};
  const std::vector<ScreenPoint> spots = calibration_targets(targets, display().width, display().height);
  bool slipped = false;
  const auto ask = [&](int target, PenTap& tap) {
    ScreenPoint p = spots[size_t(target)];
    if (target == mis_tap && !slipped) p.x += 60, slipped = true;
    tap = tap_at(session.screen, p, target, sigma_px, rng);
    session.taps.push_back(tap);
    return true;
  };
  CalibrationFit fit;
  std::string error;
  if (!run_calibration(session.screen, targets, ask, fit, error)) fail_msg("recording: %s", error.c_str());
  return session;
}

void noisy_taps_recover_the_transform_within_half_a_pixel(void**) {
  for (int targets = min_calibration_targets; targets <= max_calibration_targets; ++targets) {
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      const TapSession s = make_session(targets, pen_noise_px, -1, seed * 31 + uint64_t(targets));
      CalibrationFit fit;
      std::string error;
      if (!replay_tap_session(s, "synthetic", fit, error)) fail_msg("%s", error.c_str());
      const double worst = worst_error_px(s.screen, fit.matrix);
      if (worst > 0.5) fail_msg("%d targets, seed %llu: %.3f px off the truth", targets, (unsigned long long)seed, worst);
      assert_true(fit.rejected.empty());
      assert_true(fit.rms_px < 1.0);
    }
  }
  // Without noise the fit is the truth to the rounding of device units.
  CalibrationFit fit;
  std::string error;
  assert_true(replay_tap_session(make_session(5, 0, -1, 7), "exact", fit, error));
  assert_true(worst_error_px(display(), fit.matrix) < 0.02);
  assert_true(fit.rms_mm < 0.01);
}

void a_mis_tap_is_rejected_and_asked_again(void**) {
  for (int targets = min_calibration_targets; targets <= max_calibration_targets; ++targets) {
    const TapSession s = make_session(targets, pen_noise_px, 2, 99);
    // Fitted as first tapped, the mis-tap is among those asked again (alone from 6 targets on).
    const std::vector<ScreenPoint> spots = calibration_targets(targets, display().width, display().height);
    const std::vector<PenTap> first(s.taps.begin(), s.taps.begin() + targets);
    const CalibrationFit once = fit_calibration(s.screen, spots, first);
    assert_true(std::find(once.rejected.begin(), once.rejected.end(), 2) != once.rejected.end());
    if (targets >= 6) assert_int_equal(once.rejected.size(), 1);
    assert_int_equal(s.taps.size(), size_t(targets) + once.rejected.size());
    // The session asks again and the fit of the new taps is good.
    CalibrationFit fit;
    std::string error;
    if (!replay_tap_session(s, "mis-tap", fit, error)) fail_msg("%s", error.c_str());
    assert_true(fit.rejected.empty());
    assert_true(worst_error_px(s.screen, fit.matrix) < 0.5);
  }
  CalibrationFit fit;
  std::string error;
  // Taps all on a line cannot be fitted; taps that stay bad give up after the retries.
  TapSession line = make_session(4, 0, -1, 3);
  for (PenTap& t : line.taps) t.y = 1000;
  assert_false(replay_tap_session(line, "line", fit, error));
  assert_non_null(strstr(error.c_str(), "line"));
}

void calib_applies_the_matrix_in_fixed_point(void**) {
  CalibrationScreen s = display();
  s.area = {-1200, 300, 95440, 53860};
  furrow::calib::PenToScreen mapping(s.area, s.width, s.height);
  furrow::calib::Matrix fixed;
  assert_true(furrow::hal::settings::matrix_from(truth, fixed));
  mapping.calibrate(fixed);
  for (int32_t x = s.area.x_min; x <= s.area.x_max; x += 4019)
    for (int32_t y = s.area.y_min; y <= s.area.y_max; y += 2011) {
      furrow::fx px, py;
      mapping.map(x, y, px, py);
      const ScreenPoint want = apply_calibration(truth, s, x, y);
      // 2^-24 per coefficient and 2^-16 of the result: well under a hundredth of a pixel.
      assert_true(std::fabs(px.raw / 65536.0 - want.x) < 0.01);
      assert_true(std::fabs(py.raw / 65536.0 - want.y) < 0.01);
    }
  // The identity matrix puts the area's corners on the screen's corners.
  furrow::calib::PenToScreen identity(s.area, s.width, s.height);
  identity.calibrate(furrow::calib::Matrix{});
  furrow::fx px, py;
  identity.map(s.area.x_max, s.area.y_max, px, py);
  assert_int_equal(px.raw, 1920 * 65536);
  assert_int_equal(py.raw, 1080 * 65536);
  // Far outside the area saturates rather than wraps.
  identity.map(INT32_MAX, INT32_MIN, px, py);
  assert_true(px.raw > 0 && py.raw < 0);
}

void a_recorded_session_replays_to_the_same_matrix(void**) {
  // Recorded: the session's taps answer the targets as they are asked, and the matrix is kept.
  const TapSession recorded = make_session(7, 0.4, 5, 2024);
  CalibrationFit live;
  std::string error;
  assert_true(replay_tap_session(recorded, "live", live, error));
  const std::string text = tap_session_text(recorded);
  TapSession read;
  if (!read_tap_session(text, "session.taps", read, error)) fail_msg("%s", error.c_str());
  CalibrationFit replayed;
  assert_true(replay_tap_session(read, "session.taps", replayed, error));
  assert_string_equal(matrix_text(replayed.matrix).c_str(), matrix_text(live.matrix).c_str());
  // Damaged sessions are refused with their line.
  const std::string bad = text.substr(0, text.size() - 1) + " 7\n";
  assert_false(read_tap_session(bad, "session.taps", read, error));
  assert_non_null(strstr(error.c_str(), "session.taps:"));
  assert_false(read_tap_session("garbage\n", "g.taps", read, error));
  assert_true(read_tap_session(text.substr(0, text.find("tap ")), "short.taps", read, error));
  assert_false(replay_tap_session(read, "short.taps", replayed, error));
  assert_non_null(strstr(error.c_str(), "ends before target 0"));
  // The session kept in data/ (made through the same true matrix, one mis-tap) gives it back.
  TapSession kept;
  if (!read_tap_session(furrow_test::read_file(std::string(FURROW_SOURCE_DIR) + "/data/calibration/example.taps"),
                        "example.taps", kept, error))
    fail_msg("%s", error.c_str());
  assert_true(replay_tap_session(kept, "example.taps", replayed, error));
  assert_true(worst_error_px(kept.screen, replayed.matrix) < 0.05);
  assert_int_equal(kept.taps.size(), 7);
}

void the_matrix_goes_into_the_settings_file(void**) {
  namespace settings = furrow::hal::settings;
  const std::string path = furrow_test::group_dir() + "/furrow.conf";
  std::ofstream(path) << "# the kiosk's\n[pen]\ntip-threshold = 3,1\ncalibration-matrix = 1 0 0 0 1 0\n";
  std::string error;
  if (!settings::write_key(path, "calibration-matrix", matrix_text(truth), error)) fail_msg("%s", error.c_str());
  const std::string text = furrow_test::read_file(path);
  assert_non_null(strstr(text.c_str(), "# the kiosk's\n[pen]\ntip-threshold = 3,1\ncalibration-matrix = 1.013000"));
  assert_null(strstr(text.c_str(), "= 1 0 0 0 1 0"));
  settings::PenSettings read;
  if (!settings::load_file(path, read, error)) fail_msg("%s", error.c_str());
  furrow::calib::Matrix want;
  assert_true(settings::matrix_from(truth, want));
  assert_true(read.calibration.has_value() && *read.calibration == want);
  assert_true(read.tip_on.has_value());
  // A file without a [pen] section gets one; a bad matrix is refused with its key.
  const std::string fresh = furrow_test::group_dir() + "/new.conf";
  assert_true(settings::write_key(fresh, "calibration-matrix", "1 0 0 0 1 0", error));
  assert_string_equal(furrow_test::read_file(fresh).c_str(), "[pen]\ncalibration-matrix = 1 0 0 0 1 0\n");
  assert_false(settings::parse_text("[pen]\ncalibration-matrix = 1 0 0 0 1\n", "c.conf", read, error));
  assert_non_null(strstr(error.c_str(), "c.conf:2: calibration-matrix: expected six numbers"));
  assert_false(settings::parse_text("[pen]\ncalibration-matrix = 1 0 0 0 1 1e9\n", "c.conf", read, error));
}

// A pen recording of taps on the targets of a WxH screen through `truth`: the pen hovers in,
// lands, slides a little as it lifts, and goes up; `tapped` targets of them.
std::string tap_recording(int width, int height, int targets, int tapped) {
  CalibrationScreen s = display();
  s.width = width, s.height = height;
  furrow::hal::PenDeviceInfo info;
  info.name = "pen display";
  info.x = {0, 95440, 100};
  info.y = {0, 53860, 100};
  info.pressure = {0, 2047, 0};
  std::string text = furrow::hal::format_recording_header(info);
  const std::vector<ScreenPoint> spots = calibration_targets(targets, width, height);
  furrow_test::SplitMix64 rng{7};
  int64_t t = 0;
  for (int i = 0; i < tapped; ++i) {
    const PenTap p = tap_at(s, spots[size_t(i)], i, 0, rng);
    furrow::hal::PenSample hover{t, p.x + 900, p.y - 700, 0, 0, 0, furrow::hal::PenTool::pen, 0, true, false};
    text += furrow::hal::format_sample(hover);
    for (int k = 0; k < 5; ++k) {
      furrow::hal::PenSample down{t += 5000, p.x + (k == 4 ? 40 : 0), p.y, 900, 0, 0, furrow::hal::PenTool::pen, 0, true, true};
      text += furrow::hal::format_sample(down);
    }
    furrow::hal::PenSample up{t += 5000, p.x + 60, p.y, 0, 0, 0, furrow::hal::PenTool::pen, 0, true, false};
    text += furrow::hal::format_sample(up);
    t += 400'000;
  }
  return text;
}

void the_pen_taps_the_targets_on_the_screen(void**) {
  const std::string dir = furrow_test::group_dir();
  const std::string recording = dir + "/taps.fpen", kept = dir + "/live.taps", conf = dir + "/live.conf";
  std::ofstream(recording) << tap_recording(1280, 800, 5, 5);
  std::ofstream(conf) << "[pen]\ntip-threshold = 3,1\n";
  furrow_test::RunResult r = furrow_test::run_furrow(
      {"calibrate", "--input", recording, "--windowed", "1280x800", "--record-taps", kept, "--config", conf});
  if (r.status != 0) fail_msg("calibrate: %s", r.err.c_str());
  assert_non_null(strstr(r.out.c_str(), "5 targets on 1280x800"));
  // The matrix written is the truth, and the kept session replays to it.
  furrow::hal::settings::PenSettings written;
  std::string error;
  if (!furrow::hal::settings::load_file(conf, written, error)) fail_msg("%s", error.c_str());
  assert_true(written.calibration.has_value());
  TapSession session;
  if (!read_tap_session(furrow_test::read_file(kept), "live.taps", session, error)) fail_msg("%s", error.c_str());
  assert_int_equal(session.taps.size(), 5);
  assert_int_equal(session.screen.width, 1280);
  CalibrationFit fit;
  assert_true(replay_tap_session(session, "live.taps", fit, error));
  const double worst = worst_error_px(session.screen, fit.matrix);
  print_message("live session: worst %.3f px from the true transform\n", worst);
  assert_true(worst < 0.5);
  assert_non_null(strstr(furrow_test::read_file(conf).c_str(), ("calibration-matrix = " + matrix_text(fit.matrix)).c_str()));
  // A recording that ends before every target is tapped: one line naming it, nothing written.
  std::ofstream(recording) << tap_recording(1280, 800, 5, 3);
  r = furrow_test::run_furrow({"calibrate", "--input", recording, "--windowed", "1280x800", "--record-taps", dir + "/none.taps"});
  furrow_test::expect_one_line_error(r, "taps.fpen: the recording ended before every target was tapped");
  assert_false(std::filesystem::exists(dir + "/none.taps"));
  r = furrow_test::run_furrow({"calibrate", "--input", recording, "--targets", "12"});
  assert_int_equal(r.status, 2);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(noisy_taps_recover_the_transform_within_half_a_pixel),
      cmocka_unit_test(a_mis_tap_is_rejected_and_asked_again),
      cmocka_unit_test(calib_applies_the_matrix_in_fixed_point),
      cmocka_unit_test(a_recorded_session_replays_to_the_same_matrix),
      cmocka_unit_test(the_matrix_goes_into_the_settings_file),
      cmocka_unit_test(the_pen_taps_the_targets_on_the_screen),
  };
  return cmocka_run_group_tests(tests, furrow_test::make_group_dir, furrow_test::remove_group_dir);
}
