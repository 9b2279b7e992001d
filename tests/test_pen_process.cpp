// Pen processing (pressure curve, tip hysteresis, stuck tip, proximity-out on silence, active
// area) and the known-tablets data files, on the real recordings and descriptors.
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "hal/import/import.hpp"
#include "hal/process/process.hpp"
#include "hal/tablets/tablets.hpp"
#include "hal_input_testutil.hpp"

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
static const std::string tablets_dir = std::string(FURROW_SOURCE_DIR) + "/data/tablets";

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
  out.clear();
  proc.tick(now0 + 100000, out);
  assert_true(out.empty());
  proc.tick(now0 + 260000, out);
  assert_int_equal(out.size(), 1);
  assert_false(out[0].tip_down);
  assert_true(out[0].in_proximity);
  assert_int_equal(out[0].t_us, last.t_us + 260000);  // in the recording's clock
  assert_int_equal(out[0].x, last.x);
  out.clear();
  proc.tick(now0 + 300000, out);
  assert_true(out.empty());
  proc.tick(now0 + 700000, out);
  assert_int_equal(out.size(), 1);
  assert_false(out[0].in_proximity);
  assert_int_equal(int(out[0].tool), int(PenTool::none));
  out.clear();
  proc.tick(now0 + 2000000, out);
  assert_true(out.empty());
  // Off by default: a good tablet's pen resting still stays down.
  PenProcessor quiet(r.info, ProcessOptions{});
  quiet.feed(last, 0, out);
  out.clear();
  quiet.tick(60000000, out);
  assert_true(out.empty());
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

static void tablets_files(void** state) {
  (void)state;
  tablets::Database db;
  std::string e;
  const bool ok = db.load_directory(tablets_dir, e);
  if (!ok) print_message("%s\n", e.c_str());
  assert_true(ok);
  assert_true(db.tablets().size() >= 30);
  const tablets::Tablet* h = db.find(0x256c, 0x006d);
  assert_non_null(h);
  assert_string_equal(h->name.c_str(), "Huion H1161");
  const tablets::ModeSwitch& v2 = db.modes(*h).front();
  assert_int_equal(v2.string_descriptor, 200);
  // The mode's parameters, read from a string descriptor carrying the H1161's values, fill the
  // template into a pen with exactly the axes of the H1161's real (kernel-made) descriptor.
  const std::vector<uint8_t> string_descriptor{18, 3, 0x48, 0xda, 0x00, 0x6d, 0x88, 0x00, 0xff, 0x1f, 0xd8, 0x13,
                                               0, 0, 0, 0, 0, 0};
  tablets::ReadyMode ready;
  const tablets::StringReader answer = [&](int index, std::vector<uint8_t>& out) {
    if (index != 200) return false;
    out = string_descriptor;
    return true;
  };
  assert_true(tablets::prepare_mode(v2, answer, nullptr, ready, e));
  assert_int_equal(ready.params["x_max"], 55880);
  assert_int_equal(ready.params["resolution"], 5080);
  hid::TabletReports mine, kernel;
  assert_true(hid::read_tablet_reports(ready.descriptor, {}, {}, mine, e));
  const auto real = hal_test::read_bytes(std::string(FURROW_SHARED_DATA) + "/hid/Huion_H1161__0003:256C:006D.0008.hid.bin");
  assert_true(hid::read_tablet_reports(real, {}, {}, kernel, e));
  assert_true(hid::pen_device_info(mine.pens.front(), "H1161") == hid::pen_device_info(kernel.pens.front(), "H1161"));
  assert_int_equal(mine.pens.front().report_id, kernel.pens.front().report_id);
  // Not this mode's answer: too short, or text (a model name in every unknown descriptor).
  std::map<std::string, int64_t> params;
  assert_false(tablets::read_mode_switch_params(v2, std::vector<uint8_t>{4, 3, 1, 0}, params, e));
  std::vector<uint8_t> text{24, 3};
  for (char c : std::string("HUION_T153_1")) text.insert(text.end(), {uint8_t(c), 0});
  assert_false(tablets::read_mode_switch_params(v2, text, params, e));
  std::vector<uint8_t> rdesc;
  // Malformed files: a clear error naming the file and line.
  tablets::Database bad;
  assert_false(bad.parse("[X]\nMatchUSB=zz:01\n", "x.tablet", e));
  assert_non_null(strstr(e.c_str(), "x.tablet:2:"));
  assert_false(bad.parse("MatchUSB=056a:0001\n", "y.tablet", e));
  assert_false(bad.parse("[X]\nFrobnicate=1\n", "z.tablet", e));
  assert_false(bad.parse("[X]\nName=x\n", "w.tablet", e));
  assert_false(bad.parse("[X]\nMatchUSB=256c:*\nMode=no-such.mode\n", "m.tablet", e, tablets_dir));
  assert_non_null(strstr(e.c_str(), "m.tablet:3:"));
  assert_false(tablets::fill_report_descriptor("05 {nope:2}", params, rdesc, e));
  assert_false(tablets::fill_report_descriptor("05 0", params, rdesc, e));
  assert_false(tablets::fill_report_descriptor("{x_max/0:2}", params, rdesc, e));
}

// The Intuos4 recordings report tilt 0..127 against a declared -64..63: with the tablets
// file's quirk the tilt is centred again instead of being clamped at the top.
static void tilt_quirk(void** state) {
  (void)state;
  tablets::Database db;
  std::string e;
  assert_true(db.load_directory(tablets_dir, e));
  import::ImportOptions with;
  with.tablets = &db;
  import::Imported raw, fixed;
  const std::string path = evemu_dir + "/Wacom_Intuos4_6x9.stylus-move.events";
  assert_true(import::import_file(path, import::ImportOptions{}, raw, e));
  assert_true(import::import_file(path, with, fixed, e));
  assert_int_equal(raw.recording.samples.size(), fixed.recording.samples.size());
  int clamped_raw = 0, clamped_fixed = 0;
  for (size_t i = 0; i < raw.recording.samples.size(); ++i) {
    const PenSample &a = raw.recording.samples[i], &b = fixed.recording.samples[i];
    clamped_raw += a.tilt_x == 63;
    clamped_fixed += b.tilt_x == 63;
    assert_true(b.tilt_x >= -64 && b.tilt_x <= 63);
    if (!b.in_proximity) continue;
    // The raw values are 0..127: reported v maps to -64 + v * 127 / 127.
    if (a.tilt_x < 63) assert_int_equal(b.tilt_x, -64 + a.tilt_x);
  }
  assert_true(clamped_raw > 20);
  assert_true(clamped_fixed < clamped_raw / 4);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(pressure_curves),
      cmocka_unit_test(tip_threshold_with_hysteresis),
      cmocka_unit_test(silence_timeouts),
      cmocka_unit_test(active_area),
      cmocka_unit_test(tablets_files),
      cmocka_unit_test(tilt_quirk),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
