// Pen processing (pressure curve, tip hysteresis, stuck tip, proximity-out on silence, active
// area) on the real recordings.
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "hal/import/import.hpp"
#include "hal/process/process.hpp"
#include "tests/support/hal_input.hpp"

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow::hal;
using namespace furrow::hal::process;
namespace calib = furrow::calib;

static const std::string evemu_dir = std::string(FURROW_SHARED_DATA) + "/evemu";

static Recording recording(const std::string& name) {
  import::Imported im;
  std::string e;
  assert_true(import::import_file(evemu_dir + "/" + name, import::ImportOptions{}, im, e));
  return im.recording;
}

static void pressure_curves(void** state) {
  (void)state;
  PressureCurve c;
  std::string e;
  assert_true(PressureCurve::parse("bezier:0,0,100,100", c, e));
  for (double p = 0; p <= 1; p += 0.05) assert_true(std::fabs(c.apply(p) - p) < 1e-6);
  // A soft curve (the wacom driver's "0 75 25 100") raises mid pressures and keeps the ends.
  assert_true(PressureCurve::parse("bezier:0,75,25,100", c, e));
  assert_true(std::fabs(c.apply(0)) < 1e-9 && std::fabs(c.apply(1) - 1) < 1e-9);
  double prev = -1;
  for (double p = 0; p <= 1.0001; p += 0.01) {
    const double v = c.apply(p);
    assert_true(v >= prev);
    if (p > 0.05 && p < 0.95) assert_true(v > p);
    prev = v;
  }
  assert_false(PressureCurve::parse("bezier:0,75,25", c, e));
  assert_false(PressureCurve::parse("bezier:0,75,25,101", c, e));
  assert_false(PressureCurve::parse("gamma:0", c, e));
  assert_false(PressureCurve::parse("cubic", c, e));
  assert_non_null(strstr(e.c_str(), "cubic"));

  // Gamma on a real recording, each sample against p^g computed here.
  const Recording r = recording("Wacom_Intuos4_6x9.stylus-drag.events");
  ProcessOptions o;
  assert_true(PressureCurve::parse("gamma:0.5", o.curve, e));
  o.tip_on = o.tip_off = 0;
  PenProcessor proc(r.info, o);
  std::vector<PenSample> out;
  for (const PenSample& s : r.samples) proc.feed(s, s.t_us, out);
  assert_int_equal(out.size(), r.samples.size());
  const double max = r.info.pressure.max;
  for (size_t i = 0; i < out.size(); ++i) {
    const double want = std::round(max * std::sqrt(r.samples[i].pressure / max));
    assert_int_equal(out[i].pressure, int32_t(want));
    assert_int_equal(out[i].x, r.samples[i].x);
    assert_int_equal(out[i].tip_down, r.samples[i].tip_down);
  }
}

static int strokes(const std::vector<PenSample>& s) { return hal_test::pen_downs(s); }

static void tip_threshold_with_hysteresis(void** state) {
  (void)state;
  PenDeviceInfo info;
  info.pressure = {0, 1000, 0};
  ProcessOptions o;
  o.tip_on = 0.10;
  o.tip_off = 0.05;
  PenProcessor proc(info, o);
  std::vector<PenSample> out;
  PenSample s;
  s.in_proximity = true;
  s.tip_down = true;
  // Pressure wavering around the "on" threshold after crossing it: one stroke, not several.
  const int pressures[] = {20, 60, 90, 110, 95, 102, 70, 99, 120, 60, 51, 49, 30, 80, 95, 101, 60};
  for (size_t i = 0; i < sizeof pressures / sizeof *pressures; ++i) {
    s.pressure = pressures[i];
    s.t_us = int64_t(i) * 5000;
    proc.feed(s, s.t_us, out);
  }
  // Down at 110, up below 50 (at 49), down again at 101.
  std::vector<bool> want{false, false, false, true, true, true, true, true, true, true, true,
                         false, false, false, false, true, true};
  assert_int_equal(out.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) assert_int_equal(out[i].tip_down, want[i]);
  assert_int_equal(strokes(out), 2);
  // On a real recording with the default thresholds the strokes are the file's own.
  for (const char* name : {"Wacom_Cintiq_12WX.events", "Wacom_Intuos4_6x9.stylus-tap.events", "UC-LOGIC_Tablet_WP5540U_Pen.events"}) {
    const Recording r = recording(name);
    PenProcessor p(r.info, ProcessOptions{});
    std::vector<PenSample> o2;
    for (const PenSample& x : r.samples) p.feed(x, x.t_us, o2);
    assert_int_equal(strokes(o2), strokes(r.samples));
  }
}

// The samples proc.tick(now) hands out.
static std::vector<PenSample> tick(PenProcessor& proc, int64_t now) {
  std::vector<PenSample> out;
  proc.tick(now, out);
  return out;
}

static void silence_timeouts(void** state) {
  (void)state;
  const Recording r = recording("Wacom_Intuos4_6x9.stylus-drag.events");
  ProcessOptions o;
  o.stuck_tip_timeout_us = 250000;
  o.proximity_timeout_us = 600000;
  PenProcessor proc(r.info, o);
  std::vector<PenSample> out;
  // Play until the middle of the stroke, then the tablet goes silent (a pen that never sends tip-up).
  size_t i = 0;
  const int64_t base = 10000000;  // the caller's clock, unrelated to the recording's
  for (; i < r.samples.size(); ++i) {
    proc.feed(r.samples[i], base + r.samples[i].t_us, out);
    if (r.samples[i].tip_down && i > r.samples.size() / 2) break;
  }
  const PenSample last = r.samples[i];
  const int64_t now0 = base + last.t_us;
  assert_true(tick(proc, now0 + 100000).empty());
  const std::vector<PenSample> lifted = tick(proc, now0 + 260000);
  assert_int_equal(lifted.size(), 1);
  assert_false(lifted[0].tip_down);
  assert_true(lifted[0].in_proximity);
  assert_int_equal(lifted[0].t_us, last.t_us + 260000);  // in the recording's clock
  assert_int_equal(lifted[0].x, last.x);
  assert_true(tick(proc, now0 + 300000).empty());
  const std::vector<PenSample> away = tick(proc, now0 + 700000);
  assert_int_equal(away.size(), 1);
  assert_false(away[0].in_proximity);
  assert_int_equal(int(away[0].tool), int(PenTool::none));
  assert_true(tick(proc, now0 + 2000000).empty());
  // Off by default: a good tablet's pen resting still stays down.
  PenProcessor quiet(r.info, ProcessOptions{});
  quiet.feed(last, 0, out);
  assert_true(tick(quiet, 60000000).empty());
}

static void active_area(void** state) {
  (void)state;
  PenDeviceInfo info;
  info.x = {0, 44704, 200};
  info.y = {0, 27940, 200};
  ActiveArea a;
  calib::Area full = tablet_area(info, a);
  assert_int_equal(full.x_min, 0);
  assert_int_equal(full.x_max, 44704);
  assert_int_equal(full.y_max, 27940);
  std::string e;
  assert_true(ActiveArea::parse("0.1,0.2,0.6,0.7", a, e));
  calib::Area part = tablet_area(info, a);
  assert_int_equal(part.x_min, 4470);
  assert_int_equal(part.x_max, 26822);
  assert_int_equal(part.y_min, 5588);
  assert_int_equal(part.y_max, 19558);
  assert_int_equal(int(effective_rotation(a)), int(calib::Rotation::none));
  // Left-handed: the tablet is turned round; the area is the mirror image and the rotation +180.
  a.left_handed = true;
  calib::Area lh = tablet_area(info, a);
  assert_int_equal(lh.x_min, 44704 - 26822);
  assert_int_equal(lh.x_max, 44704 - 4470);
  assert_int_equal(lh.y_min, 27940 - 19558);
  assert_int_equal(lh.y_max, 27940 - 5588);
  assert_int_equal(int(effective_rotation(a)), int(calib::Rotation::half));
  a.rotation = calib::Rotation::cw90;
  assert_int_equal(int(effective_rotation(a)), int(calib::Rotation::ccw90));
  assert_false(ActiveArea::parse("0.5,0,0.4,1", a, e));
  assert_false(ActiveArea::parse("0,0,1", a, e));
  assert_false(ActiveArea::parse("0,0,1,1.5", a, e));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(pressure_curves),
      cmocka_unit_test(tip_threshold_with_hysteresis),
      cmocka_unit_test(silence_timeouts),
      cmocka_unit_test(active_area),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
