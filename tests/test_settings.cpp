// The pen settings (hal/settings): the configuration file read with inih, good and bad; the
// command-line values over it; and each setting's effect on the samples of the real evemu
// recordings, played through the replay path the kiosk takes (open_source on a recording).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "calib/calib.hpp"
#include "gesture/gesture.hpp"
#include "hal/hal.hpp"
#include "hal/settings/settings.hpp"
#include "tests/support/files.hpp"
#include "tests/support/hal_input.hpp"

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow::hal;
namespace calib = furrow::calib;

static const std::string evemu_dir = std::string(FURROW_SHARED_DATA) + "/evemu";
// The group's own temporary folder (made in setup, removed at the end).
static const std::string& scratch = furrow_test::group_dir();

// ---------------------------------------------------------------- the configuration file

static void config_good(void** state) {
  (void)state;
  const std::string text =
      "\xEF\xBB\xBF# Furrow kiosk\r\n"
      "; another comment\n"
      "\n"
      "[pen]\n"
      "input = evdev:/dev/input/by-id/usb-Wacom-event-mouse\n"
      "pressure-curve = 0 10 90 100   ; the wacom driver's spelling\n"
      "tip-threshold = 5,2.5\n"
      "area = 0.1, 0.2, 0.9, 0.8\n"
      "rotate = 270\n"
      "left-handed = yes\n"
      "stuck-tip-timeout-ms = 300\n"
      "proximity-timeout-ms: 0\n";
  settings::PenSettings s;
  std::string e;
  assert_true(settings::parse_text(text, "furrow.conf", s, e));
  assert_string_equal(s.input->c_str(), "evdev:/dev/input/by-id/usb-Wacom-event-mouse");
  assert_int_equal(int(s.pressure_curve->kind), int(process::PressureCurve::Kind::bezier));
  assert_true(std::fabs(s.pressure_curve->x1 - 0.0) < 1e-12 && std::fabs(s.pressure_curve->y1 - 0.1) < 1e-12);
  assert_true(std::fabs(s.pressure_curve->x2 - 0.9) < 1e-12 && std::fabs(s.pressure_curve->y2 - 1.0) < 1e-12);
  assert_true(std::fabs(*s.tip_on - 0.05) < 1e-12 && std::fabs(*s.tip_off - 0.025) < 1e-12);
  assert_true(std::fabs((*s.area)[0] - 0.1) < 1e-12 && std::fabs((*s.area)[3] - 0.8) < 1e-12);
  assert_int_equal(int(*s.rotation), int(calib::Rotation::ccw90));
  assert_true(*s.left_handed);
  assert_int_equal(*s.stuck_tip_timeout_us, 300000);
  assert_int_equal(*s.proximity_timeout_us, 0);

  // The kiosk's section beside the pen's; the pen-only reader checks it and leaves it aside.
  settings::KioskSettings kiosk;
  settings::PenSettings pen;
  assert_true(settings::parse_text("[kiosk]\nidle-timeout = 45\n[pen]\nrotate = 270\n", "k.conf", pen, kiosk, e));
  assert_int_equal(*kiosk.idle_timeout_us, 45000000);
  assert_int_equal(int(*pen.rotation), int(calib::Rotation::ccw90));
  settings::KioskSettings untouched;
  assert_true(settings::parse_text("[pen]\n", "p.conf", pen, untouched, e));
  assert_false(untouched.idle_timeout_us.has_value());
  assert_true(settings::parse_text("[kiosk]\nidle-timeout = 45\n", "k.conf", pen, e));
  settings::KioskSettings gallery;
  assert_true(settings::parse_text("[kiosk]\ngallery = /srv/gallery\ngallery-keep-sessions = 20\ngallery-max-mb = 512\n",
                                   "g.conf", pen, gallery, e));
  assert_string_equal(gallery.gallery->c_str(), "/srv/gallery");
  assert_int_equal(*gallery.gallery_keep_sessions, 20);
  assert_int_equal(*gallery.gallery_max_mb, 512);

  // An empty file and one with only a [pen] header set nothing.
  settings::PenSettings none;
  assert_true(settings::parse_text("", "empty.conf", none, e));
  assert_false(none.input || none.changes_processing());
  assert_true(settings::parse_text("[pen]\n", "header.conf", none, e));
  assert_false(none.input || none.changes_processing());

  // Every other spelling the keys take.
  struct Case {
    const char* key;
    const char* value;
  } ok[] = {{"pressure-curve", "linear"},        {"pressure-curve", "gamma:2.2"}, {"pressure-curve", "bezier:0,75,25,100"},
            {"tip-threshold", "0"},              {"tip-threshold", "3"},          {"left-handed", "FALSE"},
            {"left-handed", "off"},              {"rotate", "0"},                 {"rotate", "90"},
            {"rotate", "180"},                   {"area", "0,0,1,1"}};
  for (const Case& c : ok) {
    settings::PenSettings one;
    if (!settings::set(one, c.key, c.value, e)) fail_msg("%s = %s: %s", c.key, c.value, e.c_str());
  }
  settings::PenSettings t;
  assert_true(settings::set(t, "tip-threshold", "3", e));
  assert_true(std::fabs(*t.tip_on - 0.03) < 1e-12 && std::fabs(*t.tip_off - 0.015) < 1e-12);
}

// Each bad file gives one line naming the file, the line and the problem.
// The [kiosk] section beside [pen]; a key of one section is not the other's.
static void kiosk_section(void** state) {
  (void)state;
  settings::PenSettings pen;
  settings::KioskSettings kiosk;
  std::string e;
  assert_true(settings::parse_text("[pen]\nrotate = 90\n[kiosk]\npalette = 101010, A0b0C0\ntool-strip-side = left\n"
                                   "barrel-button = turn\nmodels = builtin:head, builtin:seashell ,data/vase.fvol\n",
                                   "furrow.conf", pen, kiosk, e));
  assert_int_equal(kiosk.models->size(), 3);
  assert_string_equal((*kiosk.models)[1].c_str(), "builtin:seashell");
  assert_string_equal((*kiosk.models)[2].c_str(), "data/vase.fvol");
  assert_int_equal(int(*pen.rotation), int(calib::Rotation::cw90));
  assert_int_equal(kiosk.palette->size(), 2);
  assert_int_equal((*kiosk.palette)[0], 0xff101010u);
  assert_int_equal((*kiosk.palette)[1], 0xffa0b0c0u);
  assert_string_equal(kiosk.tool_strip_side->c_str(), "left");
  assert_string_equal(kiosk.barrel_button->c_str(), "turn");
  settings::KioskSettings none;
  assert_true(settings::parse_text("[kiosk]\n", "k.conf", pen, none, e));
  assert_false(none.palette || none.tool_strip_side || none.barrel_button || none.models);
  assert_false(settings::parse_text("[kiosk]\nrotate = 90\n", "k.conf", pen, none, e));
  assert_non_null(std::strstr(e.c_str(), "k.conf:2: rotate: unknown key in [kiosk]"));
}

static void config_bad(void** state) {
  (void)state;
  struct Case {
    const char* text;
    const char* where;  // "name:LINE:"
    const char* says;   // part of the problem text
  } cases[] = {
      {"[pen]\nrotate = 45\n", "bad.conf:2:", "rotate: expected 0, 90, 180 or 270"},
      {"[pen]\n\n# c\nleft-handed = maybe\n", "bad.conf:4:", "left-handed: expected true or false"},
      {"[pen]\ncolour = red\n", "bad.conf:2:", "colour: unknown key"},
      {"rotate = 90\n", "bad.conf:1:", "before any section"},
      {"[display]\nsize = 10x10\n", "bad.conf:2:", "unknown section [display]"},
      {"[pen]\nrotate = 90\nrotate = 180\n", "bad.conf:3:", "given twice"},
      {"[pen]\narea = 0,0,1,1\n  rotate = 90\n", "bad.conf:3:", "given twice"},
      {"[pen]\nthis line has no equals sign\n", "bad.conf:2:", "expected [section], key = value"},
      {"[pen\nrotate = 90\n", "bad.conf:1:", "expected [section]"},
      {"[pen]\npressure-curve = cubic\n", "bad.conf:2:", "pressure-curve: expected linear, gamma:G"},
      {"[pen]\npressure-curve = 0 10 90 101\n", "bad.conf:2:", "pressure-curve: expected four numbers"},
      {"[pen]\npressure-curve = gamma:20\n", "bad.conf:2:", "gamma must be a number in 0.1..10"},
      {"[pen]\ntip-threshold = 1,2\n", "bad.conf:2:", "tip-threshold: expected ON[,OFF]"},
      {"[pen]\ntip-threshold = 2 # percent\n", "bad.conf:2:", "tip-threshold: expected ON[,OFF]"},
      {"[pen]\narea = 0.5,0,0.4,1\n", "bad.conf:2:", "area: expected LEFT,TOP,RIGHT,BOTTOM"},
      {"[pen]\narea = 0,0,1\n", "bad.conf:2:", "area: expected LEFT,TOP,RIGHT,BOTTOM"},
      {"[pen]\nstuck-tip-timeout-ms = -5\n", "bad.conf:2:", "stuck-tip-timeout-ms: expected whole milliseconds"},
      {"[pen]\nproximity-timeout-ms = 0.5\n", "bad.conf:2:", "proximity-timeout-ms: expected whole milliseconds"},
      {"[pen]\nrotate =\n", "bad.conf:2:", "rotate: no value"},
      {"[kiosk]\npalette = 2b2f3a,blue\n", "bad.conf:2:", "palette: expected colours RRGGBB"},
      {"[kiosk]\npalette = 1,2\n", "bad.conf:2:", "palette: expected colours RRGGBB"},
      {"[kiosk]\npalette = 000000,111111,222222,333333,444444,555555,666666,777777,888888\n", "bad.conf:2:", "palette: at most 8 colours"},
      {"[pen]\nrotate = 90\n[kiosk]\ntool-strip-side = middle\n", "bad.conf:4:", "tool-strip-side: expected one of auto, left, right, top, bottom"},
      {"[kiosk]\nbarrel-button = erase\n", "bad.conf:2:", "barrel-button: expected one of undo, turn"},
      {"[kiosk]\nidle = 5\n", "bad.conf:2:", "idle: unknown key in [kiosk]"},
      {"[kiosk]\nbarrel-button = undo\nbarrel-button = turn\n", "bad.conf:3:", "given twice"},
      // The first problem is the one reported, whichever kind it is.
      {"[pen]\nbroken\nrotate = 45\n", "bad.conf:2:", "expected [section]"},
      {"[pen]\nrotate = 45\nbroken\n", "bad.conf:2:", "rotate: expected"},
      // The kiosk's section.
      {"[kiosk]\nidle-timeout = 0\n", "bad.conf:2:", "idle-timeout: expected whole seconds in 1..86400, not '0'"},
      {"[pen]\nrotate = 90\n[kiosk]\nidle-timeout = 1.5\n", "bad.conf:4:", "idle-timeout: expected whole seconds"},
      {"[kiosk]\nidle-timeout = 90000\n", "bad.conf:2:", "idle-timeout: expected whole seconds"},
      {"[kiosk]\nidle-timeout = 60\nidle-timeout = 30\n", "bad.conf:3:", "given twice"},
      {"[kiosk]\nrotate = 90\n", "bad.conf:2:", "rotate: unknown key in [kiosk]"},
      {"[kiosk]\ngallery-keep-sessions = 0\n", "bad.conf:2:", "gallery-keep-sessions: expected a whole number in 1..1000000, not '0'"},
      {"[kiosk]\nidle-timeout = 5\ngallery-max-mb = 2G\n", "bad.conf:3:", "gallery-max-mb: expected a whole number"},
      {"[kiosk]\ngallery-max-mb = 1000001\n", "bad.conf:2:", "gallery-max-mb: expected a whole number"},
      {"[kiosk]\ngallery =\n", "bad.conf:2:", "gallery: expected a folder or none"},
      {"[pen]\nrotate = 90\n[kiosk]\nmodels = builtin:head,,builtin:torus\n", "bad.conf:4:", "models: expected model specs separated by commas"},
      {"[kiosk]\nmodels = \n", "bad.conf:2:", "models: expected model specs"},
      {"[kiosk]\nmodels = builtin:head, builtin:head\n", "bad.conf:2:", "models: 'builtin:head' listed twice"},
      {"[kiosk]\nmodels = a,b,c,d,e,f,g,h,i\n", "bad.conf:2:", "models: at most 8 models, not 9"},
  };
  for (const Case& c : cases) {
    settings::PenSettings s;
    std::string e;
    if (settings::parse_text(c.text, "bad.conf", s, e)) fail_msg("accepted: %s", c.text);
    if (e.rfind(c.where, 0) != 0 || e.find(c.says) == std::string::npos || e.find('\n') != std::string::npos)
      fail_msg("%s -> '%s' (expected '%s ... %s')", c.text, e.c_str(), c.where, c.says);
  }
  // A line longer than inih reads at once, and a NUL byte, are refused at their line.
  settings::PenSettings s;
  std::string e;
  assert_false(settings::parse_text("[pen]\n\ninput = " + std::string(400, 'x') + "\n", "long.conf", s, e));
  assert_true(e.rfind("long.conf:3: line longer than", 0) == 0);
  assert_false(settings::parse_text(std::string("[pen]\nrotate = 9\0", 17) + "0\n", "nul.conf", s, e));
  assert_true(e.rfind("nul.conf:2: a NUL byte", 0) == 0);
}

static void config_files(void** state) {
  (void)state;
  std::filesystem::create_directories(scratch + "/xdg/furrow");
  settings::PenSettings s;
  std::string e;
  assert_false(settings::load_file(scratch + "/missing.conf", s, e));
  assert_true(e.rfind(scratch + "/missing.conf: ", 0) == 0);
  assert_false(settings::load_file(scratch, s, e));
  assert_non_null(strstr(e.c_str(), "not a regular file"));
  const std::string path = scratch + "/xdg/furrow/furrow.conf";
  {
    std::ofstream f(path);
    f << "[pen]\nrotate = 180\n";
  }
  assert_true(settings::load_file(path, s, e));
  assert_int_equal(int(*s.rotation), int(calib::Rotation::half));
  // The commented example installations start from reads as it is and sets the defaults.
  settings::PenSettings example;
  if (!settings::load_file(std::string(FURROW_SOURCE_DIR) + "/systemd/furrow.conf.example", example, e)) fail_msg("%s", e.c_str());
  assert_false(example.input.has_value());
  assert_int_equal(int(*example.rotation), int(calib::Rotation::none));
  assert_false(*example.left_handed);
  assert_true(std::fabs(*example.tip_on - 0.02) < 1e-12 && std::fabs(*example.tip_off - 0.01) < 1e-12);
  // $XDG_CONFIG_HOME/furrow/furrow.conf is found first.
  const char* old = getenv("XDG_CONFIG_HOME");
  const std::string saved = old ? old : "";
  setenv("XDG_CONFIG_HOME", (scratch + "/xdg").c_str(), 1);
  assert_string_equal(settings::default_config_file().c_str(), path.c_str());
  setenv("XDG_CONFIG_HOME", (scratch + "/nowhere").c_str(), 1);
  const std::string fallback = settings::default_config_file();
  assert_true(fallback.empty() || fallback == "/etc/furrow/furrow.conf");
  if (old) setenv("XDG_CONFIG_HOME", saved.c_str(), 1);
  else unsetenv("XDG_CONFIG_HOME");
}

// The command line over the file: only what was given replaces the file's values.
static void command_line_over_file(void** state) {
  (void)state;
  settings::PenSettings file;
  std::string e;
  assert_true(settings::parse_text("[pen]\nrotate = 90\ntip-threshold = 4\nleft-handed = true\n", "f.conf", file, e));
  settings::PenSettings given;
  std::map<std::string, std::string> values = {{"rotate", "180"}, {"left-handed", "false"}, {"area", ""}};
  assert_true(settings::from_options(values, given, e));
  file.merge(given);
  assert_int_equal(int(*file.rotation), int(calib::Rotation::half));
  assert_false(*file.left_handed);
  assert_true(std::fabs(*file.tip_on - 0.04) < 1e-12);  // kept from the file
  assert_false(file.area.has_value());
  values = {{"rotate", "45"}};
  assert_false(settings::from_options(values, given, e));
  assert_true(e.rfind("--rotate: expected 0, 90, 180 or 270", 0) == 0);
  // A timeout given beats the tablets file's and the device default.
  settings::PenSettings t;
  assert_true(settings::set(t, "proximity-timeout-ms", "0", e));
  const input::DeviceOptions d = settings::device_options(t, input::DeviceOptions{});
  assert_true(d.proximity_timeout_us.has_value() && *d.proximity_timeout_us == 0);
  assert_false(d.stuck_tip_timeout_us.has_value());
  assert_true(std::fabs(d.processing.tip_on - 0.02) < 1e-12);  // the device default stays
}

// ---------------------------------------------------------------- effects on real recordings

// Everything a recording gives through the replay path, played fast.
static std::vector<PenSample> play(const std::string& file, const settings::PenSettings& s, PenDeviceInfo* info = nullptr) {
  ReplayOptions so;
  so.pace = ReplayPace::fast;
  so.max_samples_per_read = 1 << 20;
  std::string e;
  auto src = settings::open_source("replay:" + evemu_dir + "/" + file, s, input::DeviceOptions{}, so, e);
  if (!src) fail_msg("%s: %s", file.c_str(), e.c_str());
  std::vector<PenSample> out;
  for (int i = 0; i < 1000; ++i) {
    if (src->read(out, 0) == SourceState::finished) break;
  }
  if (info) *info = src->info();
  return out;
}

static settings::PenSettings with(std::map<std::string, std::string> values) {
  settings::PenSettings s;
  std::string e;
  if (!settings::from_options(values, s, e)) fail_msg("%s", e.c_str());
  return s;
}

static const char* const recordings[] = {"Wacom_Intuos4_6x9.stylus-drag.events", "Wacom_Cintiq_12WX.events",
                                         "UC-LOGIC_Tablet_WP5540U_Pen.events"};

static void nothing_given_changes_nothing(void** state) {
  (void)state;
  for (const char* f : recordings) {
    PenDeviceInfo raw_info, info;
    const auto raw = play(f, {}, &raw_info);
    assert_true(raw.size() > 300);
    const auto same = play(f, with({{"rotate", "0"}, {"area", "0,0,1,1"}, {"pressure-curve", "linear"}, {"tip-threshold", "0"}}), &info);
    assert_true(raw_info == info);
    assert_int_equal(same.size(), raw.size());
    for (size_t i = 0; i < raw.size(); ++i) assert_true(raw[i] == same[i]);
  }
}

static void pressure_curve_on_samples(void** state) {
  (void)state;
  for (const char* f : recordings) {
    PenDeviceInfo info;
    const auto raw = play(f, {}, &info);
    const double lo = info.pressure.min, range = double(info.pressure.max) - info.pressure.min;
    int changed = 0;
    // gamma:2 is p^2; "33.3333333 0 66.6666667 100" makes x(t) = t, so y(t) = t^3 + 3(1-t)t^2 * 1.
    const auto gamma = play(f, with({{"pressure-curve", "gamma:2"}}));
    const auto cubic = play(f, with({{"pressure-curve", "33.3333333 0 66.6666667 100"}}));
    assert_int_equal(gamma.size(), raw.size());
    assert_int_equal(cubic.size(), raw.size());
    for (size_t i = 0; i < raw.size(); ++i) {
      const double p = (raw[i].pressure - lo) / range;
      assert_int_equal(gamma[i].pressure, int32_t(std::lround(lo + p * p * range)));
      const double y = p * p * p + 3 * (1 - p) * p * p;
      assert_true(std::abs(cubic[i].pressure - int32_t(std::lround(lo + y * range))) <= 1);
      assert_int_equal(gamma[i].x, raw[i].x);
      assert_int_equal(gamma[i].tip_down, raw[i].tip_down);  // the tip follows the raw pressure
      if (gamma[i].pressure != raw[i].pressure) ++changed;
    }
    if (info.pressure.max > 0) assert_true(changed > 10);
  }
}

static int strokes(const std::vector<PenSample>& s) { return hal_test::pen_downs(s); }

static void tip_threshold_on_samples(void** state) {
  (void)state;
  int fewer_down = 0;
  for (const char* f : recordings) {
    PenDeviceInfo info;
    const auto raw = play(f, {}, &info);
    if (info.pressure.max <= info.pressure.min) continue;
    const double range = double(info.pressure.max) - info.pressure.min;
    const auto out = play(f, with({{"tip-threshold", "20,10"}}));
    assert_int_equal(out.size(), raw.size());
    // Down at 20 % of the range, up below 10 %, never down while the tablet says up.
    const int32_t on = int32_t(std::lround(info.pressure.min + 0.2 * range));
    const int32_t off = int32_t(std::lround(info.pressure.min + 0.1 * range));
    bool down = false;
    for (size_t i = 0; i < raw.size(); ++i) {
      down = raw[i].in_proximity && raw[i].tip_down && raw[i].pressure >= (down ? off : on);
      assert_int_equal(out[i].tip_down, down);
      if (raw[i].tip_down && !out[i].tip_down) ++fewer_down;
    }
    assert_true(strokes(out) <= strokes(raw) + 2);
  }
  assert_true(fewer_down > 20);
}

// The area, rotation and left-handed flip, checked against calib::PenToScreen given the area and
// the rotation directly: the kiosk maps the processed samples over their whole range.
static void area_and_rotation_on_samples(void** state) {
  (void)state;
  struct Case {
    std::map<std::string, std::string> values;
    calib::Rotation rotation;
  } cases[] = {
      {{{"area", "0.1,0.2,0.8,0.9"}}, calib::Rotation::none},
      {{{"rotate", "90"}}, calib::Rotation::cw90},
      {{{"rotate", "180"}, {"area", "0.25,0.25,0.75,0.75"}}, calib::Rotation::half},
      {{{"rotate", "270"}, {"area", "0,0.1,0.6,1"}}, calib::Rotation::ccw90},
      {{{"left-handed", "true"}, {"area", "0.3,0,1,0.7"}}, calib::Rotation::half},
      {{{"left-handed", "true"}, {"rotate", "90"}}, calib::Rotation::ccw90},
  };
  int total_outside = 0;
  for (const char* f : recordings) {
    PenDeviceInfo info;
    const auto raw = play(f, {}, &info);
    for (const Case& c : cases) {
      const settings::PenSettings s = with(c.values);
      const process::ActiveArea a = settings::processing(s, {}).area;
      assert_int_equal(int(process::effective_rotation(a)), int(c.rotation));
      const calib::Area area = process::tablet_area(info, a);
      PenDeviceInfo mapped_info;
      const auto out = play(f, s, &mapped_info);
      assert_int_equal(out.size(), raw.size());
      const bool quarter = c.rotation == calib::Rotation::cw90 || c.rotation == calib::Rotation::ccw90;
      assert_int_equal(mapped_info.x.max - mapped_info.x.min, quarter ? area.y_max - area.y_min : area.x_max - area.x_min);
      assert_int_equal(mapped_info.y.max - mapped_info.y.min, quarter ? area.x_max - area.x_min : area.y_max - area.y_min);
      const calib::PenToScreen direct(area, 1280, 800, c.rotation);
      const calib::PenToScreen kiosk(furrow::gesture::full_area(mapped_info), 1280, 800);
      int inside = 0, outside = 0;
      for (size_t i = 0; i < raw.size(); ++i) {
        const bool in = raw[i].x >= area.x_min && raw[i].x <= area.x_max && raw[i].y >= area.y_min && raw[i].y <= area.y_max;
        assert_true(out[i].x >= mapped_info.x.min && out[i].x <= mapped_info.x.max);
        assert_true(out[i].y >= mapped_info.y.min && out[i].y <= mapped_info.y.max);
        if (!in) {
          // Off the area: held at its edge with the tip up.
          ++outside;
          assert_false(out[i].tip_down);
          continue;
        }
        ++inside;
        assert_int_equal(out[i].tip_down, raw[i].tip_down);
        assert_int_equal(out[i].pressure, raw[i].pressure);
        furrow::fx ax, ay, bx, by;
        direct.map(raw[i].x, raw[i].y, ax, ay);
        kiosk.map(out[i].x, out[i].y, bx, by);
        if (ax.raw != bx.raw || ay.raw != by.raw)
          fail_msg("%s sample %zu: (%d,%d) -> (%d,%d) vs (%d,%d)", f, i, raw[i].x, raw[i].y, ax.raw, ay.raw, bx.raw, by.raw);
      }
      assert_true(inside > 100);
      total_outside += outside;
    }
  }
  assert_true(total_outside > 100);
  // What a quarter turn means: the tablet's left edge faces the top of the screen, its top edge
  // the right (calib::Rotation::cw90), on the Intuos4 recording's own extremes.
  PenDeviceInfo info;
  const auto raw = play(recordings[0], {}, &info);
  PenDeviceInfo turned_info;
  const auto turned = play(recordings[0], with({{"rotate", "90"}}), &turned_info);
  const calib::PenToScreen screen(furrow::gesture::full_area(turned_info), 1280, 800);
  size_t left = 0, top = 0;
  for (size_t i = 0; i < raw.size(); ++i) {
    if (raw[i].x < raw[left].x) left = i;
    if (raw[i].y < raw[top].y) top = i;
  }
  furrow::fx lx, ly, tx, ty;
  screen.map(turned[left].x, turned[left].y, lx, ly);
  screen.map(turned[top].x, turned[top].y, tx, ty);
  for (const PenSample& p : turned) {
    furrow::fx px, py;
    screen.map(p.x, p.y, px, py);
    assert_true(ly.raw <= py.raw);  // the leftmost sample is the highest on screen
    assert_true(tx.raw >= px.raw);  // the topmost sample is the rightmost on screen
  }
  // Tilts turn with the tablet: the pen leaning to the tablet's +y leans to the screen's -x.
  for (size_t i = 0; i < raw.size(); ++i) {
    assert_int_equal(turned[i].tilt_x, -raw[i].tilt_y);
    assert_int_equal(turned[i].tilt_y, raw[i].tilt_x);
  }
  assert_int_equal(turned_info.tilt_x.min, -info.tilt_y.max);
}

// The silence timeouts on the UC-Logic recording (a tablet without proximity), played in real
// time against a clock stepped by 1 ms: one synthesized sample per long enough gap.
static void timeouts_on_samples(void** state) {
  (void)state;
  const std::string f = "UC-LOGIC_Tablet_WP5540U_Pen.events";
  const auto raw = play(f, {});
  struct Case {
    const char* key;
    int64_t ms;
  } cases[] = {{"proximity-timeout-ms", 50}, {"stuck-tip-timeout-ms", 20}};
  for (const Case& c : cases) {
    ReplayOptions so;
    so.pace = ReplayPace::realtime;
    std::string e;
    auto src = settings::open_source("replay:" + evemu_dir + "/" + f, with({{c.key, std::to_string(c.ms)}}),
                                     input::DeviceOptions{}, so, e);
    assert_non_null(src.get());
    std::vector<PenSample> out;
    const int64_t end_us = raw.back().t_us - raw.front().t_us + 2000000;
    for (int64_t now = 0; now <= end_us; now += 1000) src->read(out, 5000000 + now);
    const bool proximity = std::strcmp(c.key, "proximity-timeout-ms") == 0;
    // Gaps after a sample in proximity (or with the tip down), and after the last one.
    int certain = 0, unsure = 0;
    for (size_t i = 0; i < raw.size(); ++i) {
      if (proximity ? !raw[i].in_proximity : !raw[i].tip_down) continue;
      const int64_t gap = i + 1 < raw.size() ? raw[i + 1].t_us - raw[i].t_us : INT64_MAX;
      if (gap > (c.ms + 2) * 1000) ++certain;
      else if (gap >= (c.ms - 2) * 1000) ++unsure;
    }
    assert_true(certain >= 2);
    const int synthesized = int(out.size()) - int(raw.size());
    if (synthesized < certain || synthesized > certain + unsure)
      fail_msg("%s=%lld: %d synthesized, expected %d (+%d)", c.key, (long long)c.ms, synthesized, certain, unsure);
    for (const PenSample& p : out) {
      if (proximity && !p.in_proximity) assert_int_equal(int(p.tool), int(PenTool::none));
    }
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(config_good),
      cmocka_unit_test(config_bad),
      cmocka_unit_test(kiosk_section),
      cmocka_unit_test(config_files),
      cmocka_unit_test(command_line_over_file),
      cmocka_unit_test(nothing_given_changes_nothing),
      cmocka_unit_test(pressure_curve_on_samples),
      cmocka_unit_test(tip_threshold_on_samples),
      cmocka_unit_test(area_and_rotation_on_samples),
      cmocka_unit_test(timeouts_on_samples),
  };
  return cmocka_run_group_tests(tests, furrow_test::make_group_dir, furrow_test::remove_group_dir);
}
