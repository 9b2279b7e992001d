// Pen processing common to every backend: a pressure curve, a tip threshold with hysteresis,
// a stuck-tip timeout and proximity-out on silence, plus the active-area settings handed to
// calib::PenToScreen (which does the area-to-screen mapping itself).
//
// Samples stay in device units: the curve maps pressure back into the device's own range, so
// everything downstream (gesture, recordings) keeps one unit system.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "calib/calib.hpp"
#include "hal/hal.hpp"

namespace furrow::hal::process {

// xf86-input-wacom's PressureCurve: a cubic Bézier from (0,0) to (1,1) through two control
// points given as "x1 y1 x2 y2" in 0..100 ("0 0 100 100" is linear); or a gamma p^g.
struct PressureCurve {
  enum class Kind : uint8_t { linear, gamma, bezier } kind = Kind::linear;
  double gamma = 1.0;
  double x1 = 0, y1 = 0, x2 = 1, y2 = 1;  // control points, 0..1
  // Normalised pressure in, normalised pressure out (both 0..1).
  double apply(double p) const;
  // "linear", "gamma:G" (0.1..10), "bezier:X1,Y1,X2,Y2", or the wacom driver's own
  // "X1 Y1 X2 Y2" (0..100 each).
  static bool parse(std::string_view text, PressureCurve& out, std::string& error);
};

// The part of the tablet the visitor draws on, as fractions of the full area (0..1), with the
// screen rotation and the left-handed flip (a left-handed tablet is turned by 180 degrees).
struct ActiveArea {
  double left = 0, top = 0, right = 1, bottom = 1;
  calib::Rotation rotation = calib::Rotation::none;
  bool left_handed = false;
  // "L,T,R,B" fractions; false with `error` when out of 0..1 or empty.
  static bool parse(std::string_view text, ActiveArea& out, std::string& error);
  // "0", "90", "180" or "270": degrees the tablet is turned clockwise (calib::Rotation).
  static bool parse_rotation(std::string_view text, calib::Rotation& out, std::string& error);
  bool whole_tablet_unturned() const {
    return left == 0 && top == 0 && right == 1 && bottom == 1 && rotation == calib::Rotation::none && !left_handed;
  }
};

// "off", or "MIN_CUTOFF,BETA[,D_CUTOFF]": decimals with up to six places, min cutoff and
// derivative cutoff in (0, 1000] Hz (the derivative cutoff defaults to 1 Hz), beta in [0, 1000].
// False with `error` ("filter 'x': problem").
bool parse_one_euro(std::string_view text, OneEuroSetting& out, std::string& error);

struct ProcessOptions {
  PressureCurve curve;
  // The tip goes down at tip_on and up below tip_off (fractions of the pressure range), so a
  // pressure wavering around one threshold does not break a stroke. 0 and 0 pass the device's
  // own tip through.
  double tip_on = 0.02, tip_off = 0.01;
  // A tip still down after this long without a sample is lifted. Only for tablets that never
  // send tip-up after a fast lift (a tablets-file quirk): a pen resting still on a good tablet
  // also goes silent, since the kernel drops repeated values. 0: off.
  int64_t stuck_tip_timeout_us = 0;
  // The pen leaves proximity after this long without a sample: for tablets that do not report
  // proximity (no BTN_TOOL_* keys, no In Range bit). 0: off.
  int64_t proximity_timeout_us = 0;
  // The part of the tablet used and how it lies; the whole tablet, unturned, changes nothing.
  ActiveArea area;
  // The smoothing the tablets file asks for: not applied here, but handed on with the samples
  // (PenSource::filters) to gesture/, which filters in fixed point.
  PenFilters filters;
};

class PenProcessor {
 public:
  PenProcessor(const PenDeviceInfo& info, const ProcessOptions& options);
  // One sample from the device, received at the caller's time now_us; appends the processed
  // sample(s) (an early tip-up before the sample when the threshold says so).
  void feed(const PenSample& in, int64_t now_us, std::vector<PenSample>& out);
  // Called when no sample came: appends a synthesized tip-up and/or proximity-out when the pen
  // has been silent past the timeouts.
  void tick(int64_t now_us, std::vector<PenSample>& out);
  const PenSample& last() const { return last_; }

 private:
  int32_t curve(int32_t raw) const;
  PenDeviceInfo info_;
  ProcessOptions options_;
  int32_t on_ = 0, off_ = 0;  // raw pressure thresholds
  bool has_pressure_ = false;
  PenSample last_;
  bool tip_ = false;
  bool have_last_ = false;
  int64_t last_now_us_ = 0;
};

// The active area as the device everything downstream sees: samples are re-expressed so that the
// area, turned as it lies, is the whole x/y range (axes swapped on a quarter turn, tilts turned
// with them). calib::PenToScreen over that whole range then maps a sample exactly as
// PenToScreen(tablet_area(), effective_rotation()) maps the raw one, so recordings, gesture and
// the canvas need not know about areas. A sample outside the area is held at its edge with the
// tip up: a stroke that leaves the area ends there instead of smearing ink along the border.
class AreaMap {
 public:
  AreaMap(const PenDeviceInfo& device, const ActiveArea& area);
  const PenDeviceInfo& info() const { return info_; }
  PenSample apply(const PenSample& s) const;

 private:
  calib::Area area_;
  calib::Rotation rotation_;
  bool identity_;
  int32_t pressure_min_;
  PenDeviceInfo info_;
};

// Wraps a source: every sample goes through a PenProcessor (then the AreaMap), and reads without
// samples tick it. info() is the AreaMap's.
std::unique_ptr<PenSource> make_processed_source(std::unique_ptr<PenSource> inner, const ProcessOptions& options);

// The calib::Area (device units) and rotation to build calib::PenToScreen from; PenToScreen
// keeps the area's aspect ratio on screen.
calib::Area tablet_area(const PenDeviceInfo& info, const ActiveArea& area);
calib::Rotation effective_rotation(const ActiveArea& area);

}  // namespace furrow::hal::process
