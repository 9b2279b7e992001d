// Calibration of a pen display: the pen taps targets shown on the screen, and a least-squares
// affine fit takes the tablet's positions to the targets. Taps far from the fit (a slip, a
// palm) are rejected and asked for again. The result is libinput's LIBINPUT_CALIBRATION_MATRIX
// (calib::Matrix: normalised device position to normalised screen position), so it also works
// outside Furrow; calib/ applies it in fixed point.
//
// A tap session (what `furrow calibrate` records and replays) is text:
//   furrow-taps 1
//   screen W H WIDTH_MM HEIGHT_MM
//   area X_MIN Y_MIN X_MAX Y_MAX
//   targets N
//   tap TARGET X Y        one a tap, in the order they came (re-asked targets again later)
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "calib/calib.hpp"

namespace furrow::host {

inline constexpr int min_calibration_targets = 4, max_calibration_targets = 9, default_calibration_targets = 5;
// A fit with a tap this far (pixels) from it holds a mis-tap.
inline constexpr double calibration_outlier_px = 8.0;
// Rounds of asking again for rejected targets before calibration gives up.
inline constexpr int calibration_rounds = 3;

struct CalibrationScreen {
  int width = 0, height = 0;           // pixels
  double width_mm = 0, height_mm = 0;  // 0: unknown (no residual in millimetres)
  calib::Area area;                    // the tablet's, device units
};

struct ScreenPoint {
  double x = 0, y = 0;  // pixels, the screen's left edge at 0 (a pixel's centre at +0.5)
};

// Where the n targets are (4..9): the corners inset by a tenth, the centre, the middles of the
// top, bottom, left and right edges.
std::vector<ScreenPoint> calibration_targets(int n, int width, int height);

struct PenTap {
  int target = 0;
  int32_t x = 0, y = 0;  // device units
};

struct CalibrationFit {
  std::array<double, 6> matrix{1, 0, 0, 0, 1, 0};  // a b c d e f
  std::vector<double> residual_px;                 // per tap used, pixels
  double rms_px = 0, max_px = 0, rms_mm = 0;
  std::vector<int> rejected;  // targets whose tap is a mis-tap, to ask again
  bool ok = false;            // enough taps, not all in a line
};

// Fits the taps (one per target); when one lies too far from the fit, `rejected` names the taps
// to ask again (those without which the others agree).
CalibrationFit fit_calibration(const CalibrationScreen& screen, const std::vector<ScreenPoint>& targets,
                               const std::vector<PenTap>& taps);

// Where the fit puts a device position (pixels).
ScreenPoint apply_calibration(const std::array<double, 6>& m, const CalibrationScreen& screen, int32_t x, int32_t y);

// The whole session: asks each target, fits, asks again for the rejected ones (up to
// calibration_rounds). `ask(target)` returns the pen's tap on it, or false when there is none
// (the error is the asker's). False with `error` when the fit cannot be made.
bool run_calibration(const CalibrationScreen& screen, int targets, const std::function<bool(int, PenTap&)>& ask,
                     CalibrationFit& fit, std::string& error);

// The six numbers of LIBINPUT_CALIBRATION_MATRIX (hal::settings::matrix_from makes them fixed point).
std::string matrix_text(const std::array<double, 6>& m);

// A recorded tap session, read and written.
struct TapSession {
  CalibrationScreen screen;
  int targets = default_calibration_targets;
  std::vector<PenTap> taps;  // in the order they came
};
bool read_tap_session(const std::string& text, const std::string& name, TapSession& out, std::string& error);
std::string tap_session_text(const TapSession& session);
// Replays a session: each target asked is answered by the session's next tap, which must be for
// it.
bool replay_tap_session(const TapSession& session, const std::string& name, CalibrationFit& fit, std::string& error);

}  // namespace furrow::host
