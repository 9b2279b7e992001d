// UC-Logic class tablets (Huion, XP-Pen, UGEE, ViewSonic, 10moons) on their real USB streams
// (shared/data/digimend): every pen stream decodes through the tablets files' vendor modes, each
// sample agrees with an independent reading of the raw report written out here from the
// protocols' byte layouts, and the counts and ranges per file are pinned. Then the report rules,
// templates and tablets-file forms on their own, and the command line.
#include <cstring>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "hal/hid/hid.hpp"
#include "hal/import/import.hpp"
#include "hal/tablets/tablets.hpp"
#include "tests/support/files.hpp"
#include "tests/support/hal_input.hpp"

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

#include "tests/support/cli.hpp"

using namespace furrow::hal;

static const std::string digimend = std::string(FURROW_SHARED_DATA) + "/digimend";
static const std::string tablets_dir = std::string(FURROW_SOURCE_DIR) + "/data/tablets";

static const tablets::Database& database() {
  static tablets::Database db;
  static bool loaded = false;
  if (!loaded) {
    std::string e;
    if (!db.load_directory(tablets_dir, e)) print_message("%s\n", e.c_str());
    loaded = true;
  }
  return db;
}

// --- An independent reading of the raw reports ------------------------------------------------

struct Raw {
  bool pen = false;  // a pen report (else a report of something else: frame, keyboard, vendor)
  int32_t x = 0, y = 0, pressure = 0, tilt_x = 0, tilt_y = 0;
  bool in_range = true, tip = false, barrel = false, barrel2 = false;
};

static int32_t le16(const std::vector<uint8_t>& r, size_t i) { return i + 1 < r.size() ? r[i] | r[i + 1] << 8 : 0; }
static int32_t s8(const std::vector<uint8_t>& r, size_t i) { return i < r.size() ? int8_t(r[i]) : 0; }

// Report `id` with the tip, barrel and second-barrel bits in byte 1 and X, Y and pressure as
// 16-bit values at bytes 2, 4 and 6: the shape of every layout here but the ViewSonic's.
static Raw buttons_xyp(const std::vector<uint8_t>& r, uint8_t id) {
  Raw p;
  if (r.size() < 8 || r[0] != id) return p;
  p.pen = true;
  p.tip = r[1] & 1;
  p.barrel = r[1] & 2;
  p.barrel2 = r[1] & 4;
  p.x = le16(r, 2), p.y = le16(r, 4), p.pressure = le16(r, 6);
  return p;
}

// UC-Logic v1 (report 7): in range sent inverted in bit 6; XP-Pen adds tilt in bytes 8 and 9;
// byte 1 at 0xe0 is the frame.
static Raw v1(const std::vector<uint8_t>& r) {
  Raw p = buttons_xyp(r, 7);
  if (!p.pen || r[1] == 0xe0) return Raw{};
  p.in_range = !(r[1] & 0x40);
  p.tilt_x = s8(r, 8), p.tilt_y = s8(r, 9);
  return p;
}

// UC-Logic v2 (report 8): in range bit 7; X and Y high bytes at 8 and 9; tilts at 10 and 11,
// Y the other way; byte 1 at 0xe0, 0xf0, 0xf1 is the frame.
static Raw v2(const std::vector<uint8_t>& r) {
  Raw p = buttons_xyp(r, 8);
  if (!p.pen || r.size() < 12 || r[1] == 0xe0 || r[1] == 0xf0 || r[1] == 0xf1) return Raw{};
  p.in_range = r[1] & 0x80;
  p.x |= r[8] << 16, p.y |= r[9] << 16;
  p.tilt_x = s8(r, 10), p.tilt_y = -s8(r, 11);
  return p;
}

// A pen as a mouse (report 9), with an in-range bit when `in_range_bit` is not 0.
static Raw pointer(const std::vector<uint8_t>& r, uint8_t in_range_bit) {
  Raw p = buttons_xyp(r, 9);
  if (p.pen && in_range_bit) p.in_range = r[1] & in_range_bit;
  return p;
}

// 10moons (report 5, a standard digitizer): in range bit 6; bit 2 is the eraser there.
static Raw tenmoons(const std::vector<uint8_t>& r) {
  Raw p = buttons_xyp(r, 5);
  if (!p.pen) return p;
  p.barrel2 = false;
  p.in_range = r[1] & 0x40;
  return p;
}

// ViewSonic PD1011 (report 2): X, Y, then in range (bit 1) and tip (bit 2) in byte 5, pressure.
static Raw viewsonic(const std::vector<uint8_t>& r) {
  Raw p;
  if (r.size() < 8 || r[0] != 2) return p;
  p.pen = true;
  p.x = le16(r, 1), p.y = le16(r, 3), p.pressure = le16(r, 6);
  p.in_range = r[5] & 2;
  p.tip = r[5] & 4;
  return p;
}

using Layout = std::function<Raw(const std::vector<uint8_t>&)>;

// --- The streams ---------------------------------------------------------------------------

struct Expect {
  const char* file;
  Layout layout;
  int samples, in_range, tip_down, max_pressure, barrel, barrel2;
  int tilt_x_min, tilt_x_max, tilt_y_min, tilt_y_max;
  int outside;  // in-range samples outside the declared ranges (none but the ViewSonic's edge)
  int pad_events;
};

static const Layout v1_layout = v1, v2_layout = v2, tenmoons_layout = tenmoons, viewsonic_layout = viewsonic;
static const Layout pointer_layout = [](const std::vector<uint8_t>& r) { return pointer(r, 0); };
static const Layout pointer_in_range_layout = [](const std::vector<uint8_t>& r) { return pointer(r, 0x80); };

// clang-format off
static const Expect streams[] = {
  // file                                    layout                   samples in-range tip  maxp barrel b2  tilt x     tilt y   out pad
  {"10moons_10x6/pen_buttons.hidrec",          tenmoons_layout,         1013, 1013,    0,   0,   0,    0,  0, 0,     0, 0,     0,  4},
  {"10moons_10x6/pen_coords.hidrec",           tenmoons_layout,         1074, 1074,  708, 1675,  0,    0,  0, 0,     0, 0,     0,  0},
  {"10moons_10x6/pen_pressure.hidrec",         tenmoons_layout,          926,  926,  729, 2047,  0,    0,  0, 0,     0, 0,     0,  0},
  {"10moons_10x6/pen_tilt.hidrec",             tenmoons_layout,         2578, 2578, 1683, 1470,  0,    0,  0, 0,     0, 0,     0,  0},
  {"Huion_580/pen_buttons.hidrec",             pointer_layout,           840,  840,    0,   0,  12,    2,  0, 0,     0, 0,     0,  0},
  {"Huion_580/pen_coords.hidrec",              pointer_layout,          2798, 2798, 2519, 1103,  0,    0,  0, 0,     0, 0,     0,  0},
  {"Huion_580/pen_pressure.hidrec",            pointer_layout,           511,  511,  258, 2047,  0,    0,  0, 0,     0, 0,     0,  0},
  {"Huion_580/proprietary_pen_buttons.hidrec", v1_layout,               1188, 1187,   70,  238, 51,   31,  0, 0,     0, 0,     0,  0},
  {"Huion_580/proprietary_pen_pressure.hidrec", v1_layout,               511,  510,  205, 2047,  0,    0,  0, 0,     0, 0,     0,  0},
  {"Huion_New_1060_Plus/pen_buttons.hidrec",   v2_layout,               1766, 1760,    0,   0,   0,   29,  0, 0,     0, 0,     0,  0},
  {"Huion_New_1060_Plus/pen_coords.hidrec",    v2_layout,               3473, 3468, 3132, 8191,  0,    0,  0, 0,     0, 0,     0,  0},
  {"Huion_New_1060_Plus/pen_pressure.hidrec",  v2_layout,               1538, 1537, 1029, 8191,  0,    0,  0, 0,     0, 0,     0,  0},
  {"UC-Logic_H850S/pen_buttons.hidrec",        pointer_in_range_layout,  936,  935,    0,   0,  35,   46,  0, 0,     0, 0,     0,  0},
  {"UC-Logic_H850S/pen_coords.hidrec",         pointer_in_range_layout,  919,  915,  802,  961,  0,    0,  0, 0,     0, 0,     0,  0},
  {"UC-Logic_H850S/pen_pressure.hidrec",       pointer_in_range_layout,  801,  800,  764, 1023,  0,    0,  0, 0,     0, 0,     0,  0},
  {"Ugee_M708/pen_buttons.hidrec",             pointer_layout,           366,  366,   35,   10, 64,   28,  0, 0,     0, 0,     0,  0},
  {"Ugee_M708/pen_coords.hidrec",              pointer_layout,          1988, 1988, 1713, 2047, 103,   0,  0, 0,     0, 0,     0,  0},
  {"Ugee_M708/pen_pressure.hidrec",            pointer_layout,           974,  974,  701, 2047,  0,    0,  0, 0,     0, 0,     0,  0},
  {"ViewSonic_PD1011/pen_coords.hidrec",       viewsonic_layout,         940,  923,  759, 2047,  0,    0,  0, 0,     0, 0,     2,  0},
  {"ViewSonic_PD1011/pen_pressure.hidrec",     viewsonic_layout,        1769, 1766, 1598, 2047,  0,    0,  0, 0,     0, 0,     0,  0},
  {"XP-Pen_Deco_01_v2_revb/pen_buttons.hidrec",  v1_layout,              968,  963,    0,   0,  61,   56,  0, 38,    0, 60,    0,  0},
  {"XP-Pen_Deco_01_v2_revb/pen_coords.hidrec",   v1_layout,             4697, 4693, 1585, 8191,  0,    0, -1, 60,    0, 60,    0,  0},
  {"XP-Pen_Deco_01_v2_revb/pen_pressure.hidrec", v1_layout,             2713, 2712, 2491, 8191,  0,    0,  0, 35,    0, 17,    0,  0},
  {"XP-Pen_Deco_01_v2_revb/pen_tilt.hidrec",     v1_layout,             5594, 5593, 3854, 8191,  0,    0, -60, 60, -60, 30,    0,  0},
  {"XP-Pen_G430/pen_buttons.hidrec",           pointer_layout,          4984, 4984,   29,   60, 655, 938,  0, 0,     0, 0,     0,  0},
  {"XP-Pen_G430/pen_coords.hidrec",            pointer_layout,          2619, 2619, 1289, 1280,  0,    0,  0, 0,     0, 0,     0,  0},
  {"XP-Pen_G430/pen_pressure.hidrec",          pointer_layout,          2453, 2453, 1533, 2047,  0,    0,  0, 0,     0, 0,     0,  0},
  {"XP-Pen_G430/pen_tilt.hidrec",              pointer_layout,          2967, 2967, 1957,  642,  0,    0,  0, 0,     0, 0,     0,  0},
};
// clang-format on

static import::Imported import_stream(const std::string& file) {
  import::ImportOptions o;
  o.tablets = &database();
  import::Imported im;
  std::string e;
  const bool ok = import::import_file(digimend + "/" + file, o, im, e);
  if (!ok) print_message("%s: %s\n", file.c_str(), e.c_str());
  assert_true(ok);
  return im;
}

static bool within(int32_t v, const AxisRange& r) { return v >= r.min && v <= r.max; }

static void check_stream(const Expect& x) {
  const import::Imported im = import_stream(x.file);
  const std::vector<PenSample>& s = im.recording.samples;
  const PenDeviceInfo& info = im.recording.info;
  // Sample by sample against the raw reports read with the protocol's layout.
  size_t i = 0;
  for (const auto& report : hal_test::hid_recorder_reports(furrow_test::read_file(digimend + "/" + x.file))) {
    const Raw r = x.layout(report);
    if (!r.pen) continue;
    assert_true(i < s.size());
    const PenSample& p = s[i++];
    if (p.x != r.x || p.y != r.y || p.pressure != r.pressure || p.tip_down != (r.tip && r.in_range))
      print_message("%s sample %zu: %d %d %d tip %d, raw %d %d %d tip %d\n", x.file, i - 1, p.x, p.y, p.pressure, p.tip_down,
                    r.x, r.y, r.pressure, r.tip);
    assert_int_equal(p.x, r.x);
    assert_int_equal(p.y, r.y);
    assert_int_equal(p.pressure, r.pressure);
    assert_int_equal(p.in_proximity, r.in_range || r.tip);
    assert_int_equal(p.tip_down, r.tip && (r.in_range || r.tip));
    assert_int_equal((p.buttons & button_stylus) != 0, r.barrel);
    assert_int_equal((p.buttons & button_stylus2) != 0, r.barrel2);
    assert_int_equal(p.tilt_x, info.tilt_x.max > 0 ? r.tilt_x : 0);
    assert_int_equal(p.tilt_y, info.tilt_y.max > 0 ? r.tilt_y : 0);
  }
  assert_int_equal(i, s.size());
  // The pinned counts and ranges.
  int in_range = 0, tip = 0, max_p = 0, barrel = 0, barrel2 = 0, outside = 0;
  int tx0 = 0, tx1 = 0, ty0 = 0, ty1 = 0;
  for (const PenSample& p : s) {
    if (!p.in_proximity) continue;
    ++in_range;
    if (!within(p.x, info.x) || !within(p.y, info.y) || !within(p.pressure, info.pressure)) ++outside;
    if (p.tip_down) ++tip, max_p = std::max(max_p, p.pressure);
    barrel += (p.buttons & button_stylus) != 0;
    barrel2 += (p.buttons & button_stylus2) != 0;
    tx0 = std::min(tx0, p.tilt_x), tx1 = std::max(tx1, p.tilt_x);
    ty0 = std::min(ty0, p.tilt_y), ty1 = std::max(ty1, p.tilt_y);
  }
  print_message("%-44s %5zu samples, x 0..%d y 0..%d pressure 0..%d\n", x.file, s.size(), info.x.max, info.y.max,
                info.pressure.max);
  assert_int_equal(s.size(), x.samples);
  assert_int_equal(in_range, x.in_range);
  assert_int_equal(tip, x.tip_down);
  assert_int_equal(max_p, x.max_pressure);
  assert_int_equal(barrel, x.barrel);
  assert_int_equal(barrel2, x.barrel2);
  assert_int_equal(tx0, x.tilt_x_min);
  assert_int_equal(tx1, x.tilt_x_max);
  assert_int_equal(ty0, x.tilt_y_min);
  assert_int_equal(ty1, x.tilt_y_max);
  assert_int_equal(outside, x.outside);
  assert_int_equal(im.recording.pad_events.size(), x.pad_events);
}

static void every_pen_stream(void** state) {
  (void)state;
  int checked = 0;
  for (const Expect& x : streams) {
    check_stream(x);
    ++checked;
  }
  // Every pen stream of the folder is in the table.
  int files = 0;
  for (const std::string& dir : furrow_test::dir_entries(digimend))
    for (const std::string& n : furrow_test::files_with_suffix(digimend + "/" + dir, ".hidrec")) {
      const std::string name = n.substr(n.rfind('/') + 1);
      files += name.rfind("pen_", 0) == 0 || name.rfind("proprietary_pen_", 0) == 0;
    }
  assert_int_equal(checked, files);
  assert_int_equal(files, 28);
}

// A stream with no probe or facts beside it, as recorded and as if from a product of the same
// maker nobody has listed: the vendor's family entry's modes read it, with the modes' assumed
// parameters where the tablet's answer is missing. The samples are the same as with the probe,
// and every one lies within the ranges declared. The ViewSonic's fixed template is its
// product's alone: another ViewSonic product is not known to share it. The G430's mouse mode
// declares pressure 0..1023 and sends 0..2047: only its own entry knows, so as another product
// its presses go beyond the declared range (but decode the same).
static void streams_without_probe_or_known_product(void** state) {
  (void)state;
  for (const Expect& x : streams) {
    const std::string text = furrow_test::read_file(digimend + "/" + x.file);
    const std::vector<PenSample> probed = import_stream(x.file).recording.samples;
    const bool own_product_only = std::string(x.file).rfind("ViewSonic", 0) == 0;
    const bool own_pressure_range = std::string(x.file).rfind("XP-Pen_G430", 0) == 0;
    for (const bool unlisted : {false, true}) {
      if (unlisted && own_product_only) continue;
      std::string t = text;
      const size_t i = t.find("\nI: 3 ");
      assert_true(i != std::string::npos);
      if (unlisted) t.replace(i + 10, 5, " fff0");  // "\nI: 3 VVVV PPPP": the product
      import::ImportOptions o;
      o.tablets = &database();
      import::Imported im;
      std::string e;
      if (!import::import_hid_recorder(t, im, e, o)) print_message("%s%s: %s\n", x.file, unlisted ? " (unlisted)" : "", e.c_str()), fail();
      const std::vector<PenSample>& s = im.recording.samples;
      const PenDeviceInfo& info = im.recording.info;
      assert_int_equal(s.size(), probed.size());
      int outside = 0;
      for (size_t k = 0; k < s.size(); ++k) {
        assert_int_equal(s[k].x, probed[k].x);
        assert_int_equal(s[k].y, probed[k].y);
        assert_int_equal(s[k].pressure, probed[k].pressure);
        assert_int_equal(s[k].tip_down, probed[k].tip_down);
        assert_int_equal(s[k].buttons, probed[k].buttons);
        assert_int_equal(s[k].tilt_x, probed[k].tilt_x);
        if (s[k].in_proximity && (!within(s[k].x, info.x) || !within(s[k].y, info.y) || !within(s[k].pressure, info.pressure)))
          ++outside;
      }
      if (outside != x.outside) print_message("%s%s: %d samples outside the ranges\n", x.file, unlisted ? " (unlisted)" : "", outside);
      if (!(unlisted && own_pressure_range)) assert_int_equal(outside, x.outside);
      assert_int_equal(im.recording.pad_events.size(), x.pad_events);
    }
  }
}

// What each stream is read as: the vendor mode, the axis ranges of the mode's parameters.
static void modes_and_ranges(void** state) {
  (void)state;
  struct Case {
    const char* file;
    const char* mode;  // in the import's notes, or "" for none
    int x_max, y_max, pressure_max, x_resolution;
  };
  static const Case cases[] = {
      {"Huion_580/pen_coords.hidrec", "", 2048, 2048, 2047, 0},  // the mouse mode: no units declared
      {"Huion_580/proprietary_pen_pressure.hidrec", "uclogic-v1, parameters from string descriptor 100", 32000, 20000, 2047, 157},
      {"Huion_New_1060_Plus/pen_coords.hidrec", "uclogic-v2, parameters from string descriptor 200", 50800, 31750, 8191, 200},
      {"XP-Pen_Deco_01_v2_revb/pen_tilt.hidrec", "ugee-v1, parameters from string descriptor 100", 32767, 32767, 8191, 129},
      {"XP-Pen_G430/pen_pressure.hidrec", "xp-pen-g430-mouse, parameters from string descriptor 100", 32767, 32767, 2047, 143},
      {"ViewSonic_PD1011/pen_coords.hidrec", "viewsonic-pd1011, parameters from the template itself", 43392, 27120, 2047, 200},
      {"UC-Logic_H850S/pen_coords.hidrec", "", 32000, 20000, 1023, 157},
  };
  for (const Case& c : cases) {
    const import::Imported im = import_stream(c.file);
    std::string notes;
    for (const std::string& n : im.notes) notes += n + "\n";
    if (*c.mode) assert_non_null(strstr(notes.c_str(), c.mode));
    else assert_null(strstr(notes.c_str(), "vendor mode"));
    const PenDeviceInfo& i = im.recording.info;
    assert_int_equal(i.x.max, c.x_max);
    assert_int_equal(i.y.max, c.y_max);
    assert_int_equal(i.pressure.max, c.pressure_max);
    assert_int_equal(i.x.resolution, c.x_resolution);
  }
  // Without string descriptors the tablet's facts give the v2 parameters: 10 x 6 inches at
  // 5080 lines per inch (the tablet says 6.25 inches when asked).
  const std::string text = furrow_test::read_file(digimend + "/Huion_New_1060_Plus/pen_coords.hidrec");
  import::ImportOptions o;
  o.tablets = &database();
  o.facts = std::map<std::string, int64_t>{{"x_max", 50800}, {"y_max", 30480}, {"pressure_max", 2047}, {"resolution", 5080}};
  import::Imported im;
  std::string e;
  assert_true(import::import_hid_recorder(text, im, e, o));
  assert_int_equal(im.recording.info.y.max, 30480);
  assert_int_equal(im.recording.samples.size(), 3473);
  // Recorded string descriptors are what the tablet said: without the mode's, no mode (and this
  // interface's own descriptor declares no pen).
  o.string_descriptors = std::map<int, std::vector<uint8_t>>{};
  assert_false(import::import_hid_recorder(text, im, e, o));
  assert_non_null(strstr(e.c_str(), "no pen field"));
}

// Frame buttons: pad button events in the order pressed, or the keys of frames that act as a keyboard.
static void frame_buttons(void** state) {
  (void)state;
  struct Case {
    const char* file;
    PadControl control;
    std::vector<uint32_t> pressed;  // numbers (buttons) or usages (keys) in the order pressed
  };
  const Case cases[] = {
      {"Huion_New_1060_Plus/frame_buttons.hidrec", PadControl::button, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}},
      {"UC-Logic_H850S/frame_buttons.hidrec", PadControl::button, {17, 18, 14, 15, 6, 2, 13, 12}},
      {"10moons_10x6/frame_buttons.hidrec", PadControl::key, {0x070008, 0x0700e0, 0x070057, 0x07002f, 0x07002b, 0x0700e2}},
      {"Ugee_M708/frame_buttons.hidrec",
       PadControl::key,
       {0x0700e2, 0x07003d, 0x0700e0, 0x070016, 0x0700e1, 0x070056, 0x0700e1, 0x070057, 0x0700e0, 0x07001a, 0x0700e0,
        0x070019, 0x0700e0, 0x07001b, 0x0700e0, 0x070006}},
      {"XP-Pen_Deco_01_v2_revb/frame_buttons.hidrec",
       PadControl::key,
       {0x070005, 0x070008, 0x07000c, 0x07002c, 0x0700e0, 0x0700e2, 0x07001d, 0x0700e0, 0x070016, 0x0700e0, 0x070057,
        0x0700e0, 0x070056}},
      // The 10moons pen's barrel button sends Ctrl+Z.
      {"10moons_10x6/pen_buttons.hidrec", PadControl::key, {0x0700e0, 0x07001d}},
  };
  for (const Case& c : cases) {
    const import::Imported im = import_stream(c.file);
    std::vector<uint32_t> pressed;
    int held = 0;
    int64_t last_t = 0;
    for (const PadEvent& e : im.recording.pad_events) {
      assert_int_equal(int(e.control), int(c.control));
      assert_true(e.t_us >= last_t);
      last_t = e.t_us;
      if (e.value) pressed.push_back(e.number);
      held += e.value ? 1 : -1;
      assert_true(held >= 0);
    }
    assert_int_equal(held, 0);  // every press released
    assert_true(pressed == c.pressed);
  }
}

// --- Rules, templates, tablets files ------------------------------------------------------

static void report_rules(void** state) {
  (void)state;
  using Op = hid::ReportRule::Op;
  const std::vector<hid::ReportRule> rules{{Op::subreport, 8, 1, 0xe0, 0xf7, {}}, {Op::bytes, 8, 0, 0, 0, {0, 1, 3, 2}},
                                           {Op::xor_mask, 8, 1, 0x40, 0, {}},     {Op::negate, 8, 3, 0, 0, {}},
                                           {Op::map_value, 0xf7, 2, 2, 0xff, {}}};
  std::vector<uint8_t> r{8, 0x81, 0x10, 0x20};
  assert_true(hid::apply_report_rules(rules, r));
  assert_true((r == std::vector<uint8_t>{8, 0xc1, 0x20, 0xf0}));  // swapped, bit 6 flipped, byte 3 negated
  r = {8, 0xe0, 2, 5};
  assert_true(hid::apply_report_rules(rules, r));
  assert_true((r == std::vector<uint8_t>{0xf7, 0xe0, 0xff, 5}));  // a subreport, then its own rule
  r = {9, 1, 2};
  assert_false(hid::apply_report_rules(rules, r));
  r = {8};  // too short for every byte a rule names: unchanged, no crash
  hid::apply_report_rules(rules, r);
  assert_int_equal(r.size(), 1);
  // The text form, with errors naming the line.
  std::vector<hid::ReportRule> parsed;
  std::string e;
  assert_true(tablets::parse_report_rules("05 0d\n@subreport 0x08 1 0xe0 0xf7\n@bytes 8 0 1 3 2 # swap\n@xor 8 1 64\n"
                                          "@negate 8 3\n@map 0xf7 2 2 255\n",
                                          parsed, e));
  assert_true(parsed == rules);
  assert_false(tablets::parse_report_rules("\n@frobnicate 1 2\n", parsed, e));
  assert_non_null(strstr(e.c_str(), "line 2"));
  assert_false(tablets::parse_report_rules("@xor 8 1\n", parsed, e));
  assert_false(tablets::parse_report_rules("@xor 8 1 256\n", parsed, e));
  assert_false(tablets::parse_report_rules("@bytes 8\n", parsed, e));
}

// The first mode the tablets files give a VID:PID, which must be `name`.
static const tablets::ModeSwitch& first_mode(uint16_t vendor, uint16_t product, const char* name) {
  const tablets::Tablet* t = database().find(vendor, product);
  assert_non_null(t);
  const tablets::ModeSwitch& m = database().modes(*t).front();
  assert_string_equal(m.name.c_str(), name);
  return m;
}

// The v2 frame's touch strip and dial, and a pad button held when the tablet goes away.
static void strip_dial_and_unplug(void** state) {
  (void)state;
  const tablets::ModeSwitch& v2 = first_mode(0x256c, 0x006e, "uclogic-v2");
  const std::map<std::string, int64_t> facts{{"x_max", 50800}, {"y_max", 31750}, {"pressure_max", 8191}, {"resolution", 5080}};
  tablets::ReadyMode ready;
  std::string e;
  assert_true(tablets::prepare_mode(v2, nullptr, &facts, ready, e));
  const auto own = furrow_test::read_bytes(std::string(FURROW_SHARED_DATA) + "/hid/Huion_H1161__0003:256C:006D.0008.hid.bin");
  hid::TabletReports reports;
  assert_true(hid::read_tablet_reports(own, ready.descriptor, ready.rules, reports, e));
  hid::PenDecoder d;
  assert_true(d.init(std::move(reports), "v2", e));
  PenSample s;
  const std::vector<std::vector<uint8_t>> in{
      {8, 0xf0, 1, 0, 0, 3, 0, 0, 0, 0, 0, 0},  // strip touched at 3
      {8, 0xf0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0},  // released
      {8, 0xf1, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0},  // dial one step on
      {8, 0xf1, 1, 0, 0, 2, 0, 0, 0, 0, 0, 0},  // and one back
      {8, 0xe0, 1, 1, 0, 0x80, 0, 0, 0, 0, 0, 0},  // button 16 down
      // The pen with 24-bit X = 0x012345 and Y = 0x010203, tilt 10 and -20 (sent as 20).
      {8, 0x81, 0x45, 0x23, 0x03, 0x02, 0x00, 0x10, 0x01, 0x01, 10, 20},
  };
  for (size_t i = 0; i + 1 < in.size(); ++i) assert_false(d.decode(in[i], int64_t(i) * 1000, s));
  assert_true(d.decode(in.back(), 9000, s));
  assert_int_equal(s.x, 0x012345);
  assert_int_equal(s.y, 0x010203);
  assert_int_equal(s.pressure, 0x1000);
  assert_int_equal(s.tilt_x, 10);
  assert_int_equal(s.tilt_y, -20);
  assert_true(s.tip_down && s.in_proximity);
  assert_true(d.lost(10000, s));
  std::vector<PadEvent> pad;
  d.take_pad_events(pad);
  const std::vector<PadEvent> expected{{0, PadControl::strip, 1, 3},     {1000, PadControl::strip, 1, 0},
                                       {2000, PadControl::dial, 1, 1},   {3000, PadControl::dial, 1, -1},
                                       {4000, PadControl::button, 16, 1}, {10000, PadControl::button, 16, 0}};
  assert_true(pad == expected);
}

// The UGEE v2 protocol (no recording of it here): its switch report goes out before string
// descriptor 100 is read, and a recording of report 2 reads through its template.
static void ugee_v2(void** state) {
  (void)state;
  const tablets::ModeSwitch& m = first_mode(0x28bd, 0x0935, "ugee-v2");
  const std::vector<uint8_t> params{0x0c, 3, 0x38, 0x63, 0x03, 0x3e, 8, 0, 0xff, 0x1f, 0xec, 0x09};
  std::vector<std::string> calls;
  const tablets::StringReader read = [&](int index, std::vector<uint8_t>& out) {
    calls.push_back("read " + std::to_string(index));
    out = params;
    return true;
  };
  bool writes = true;
  const tablets::OutputWriter write = [&](int endpoint, std::span<const uint8_t> report) {
    calls.push_back("write " + std::to_string(endpoint) + " " + std::to_string(report.size()) + " " + std::to_string(report[1]));
    return writes;
  };
  tablets::ReadyMode ready;
  std::string e;
  assert_true(tablets::prepare_mode(m, read, nullptr, ready, e, write));
  assert_true((calls == std::vector<std::string>{"write 3 10 176", "read 100"}));
  assert_int_equal(ready.params["buttons"], 8);
  writes = false;
  assert_false(tablets::prepare_mode(m, read, nullptr, ready, e, write));
  assert_non_null(strstr(e.c_str(), "switch report"));
  // A recording: the Deco 01 v2's pen interface descriptor, a pen report and a frame report.
  const std::string own = furrow_test::read_file(digimend + "/XP-Pen_Deco_01_v2_revb/pen_coords.hidrec");
  const std::string r_line = own.substr(own.find("\nR: ") + 1, own.find('\n', own.find("\nR: ") + 1) - own.find("\nR: "));
  const std::string text = r_line + "I: 3 28bd 0935\n"
                           "E: 0.000000 10 02 a1 79 3b 65 3c ff 1f 22 f4\n"  // tip, X 15225, Y 15461, pressure 8191
                           "E: 0.004000 10 02 f0 05 00 00 00 00 00 00 00\n"  // frame buttons 1 and 3
                           "E: 0.008000 10 02 c0 79 3b 65 3c 00 00 00 00\n";
  import::ImportOptions o;
  o.tablets = &database();
  o.string_descriptors = std::map<int, std::vector<uint8_t>>{{100, params}};
  import::Imported im;
  assert_true(import::import_hid_recorder(text, im, e, o));
  assert_int_equal(im.recording.samples.size(), 2);
  const PenSample& s = im.recording.samples[0];
  assert_true(s.x == 15225 && s.y == 15461 && s.pressure == 8191 && s.tilt_x == 34 && s.tilt_y == -12);
  assert_true(s.tip_down && s.in_proximity);
  assert_false(im.recording.samples[1].in_proximity);
  assert_int_equal(im.recording.info.x.max, 25400);
  const std::vector<PadEvent> frame{{4000, PadControl::button, 1, 1}, {4000, PadControl::button, 3, 1}};
  assert_true(im.recording.pad_events == frame);
}

static void tablets_forms(void** state) {
  (void)state;
  const tablets::Database& db = database();
  // A product the files do not name gets its vendor's family entry and modes.
  const tablets::Tablet* other = db.find(0x28bd, 0x1234);
  assert_non_null(other);
  assert_true(other->any_product);
  assert_string_equal(db.modes(*other).front().name.c_str(), "ugee-v1");
  const tablets::Tablet* deco = db.find(0x28bd, 0x0905);
  assert_string_equal(deco->name.c_str(), "XP-Pen Deco01 V2");
  const tablets::Tablet* remote = db.find(0x28bd, 0x0202);
  assert_true(db.modes(*remote).empty());  // Mode=none
  assert_null(db.find(0x1234, 0x5678));
  assert_string_equal(tablets::describe_modes(db, *db.find(0x256c, 0x006e)).c_str(),
                      "uclogic-v2 (string descriptor 200), then uclogic-v1 (string descriptor 100)");
  // Broken files: one line naming the file and the problem.
  const std::string dir = furrow_test::group_dir();
  auto fails = [&](const char* tablet, const char* mode, const char* rdesc, const char* expect) {
    furrow_test::write_text(dir + "/t.mode", mode);
    furrow_test::write_text(dir + "/t.rdesc", rdesc);
    tablets::Database bad;
    std::string e;
    assert_false(bad.parse(tablet, dir + "/x.tablet", e, dir));
    if (!strstr(e.c_str(), expect)) print_message("%s\n", e.c_str());
    assert_non_null(strstr(e.c_str(), expect));
    assert_null(strchr(e.c_str(), '\n'));
  };
  fails("[T]\nMatchUSB=1:*\nMode=t.mode\n", "ModeSwitch=string-descriptor:300\n", "", "t.mode:1: ModeSwitch needs");
  fails("[T]\nMatchUSB=1:*\nMode=t.mode\n", "Frob=1\n", "", "t.mode:1: unknown key 'Frob'");
  fails("[T]\nMatchUSB=1:*\nMode=t.mode\n", "ModeSwitchReportDescriptor=t.rdesc\n", "05 {nope:2}", "unknown parameter 'nope'");
  fails("[T]\nMatchUSB=1:*\nMode=t.mode\n", "ModeSwitchReportDescriptor=t.rdesc\n", "c0", "template: offset");
  fails("[T]\nMatchUSB=1:*\nMode=t.mode\n", "ModeSwitchReportDescriptor=t.rdesc\n", "@xor 1\n", "template: line 1");
  fails("[T]\nMatchUSB=1:2\nModeSwitchParams=x:le24@2\n", "", "", "[T] mode 'inline' has no ModeSwitchReportDescriptor");
  fails("[T]\nMatchUSB=1:2\nModeSwitchReportDescriptor=t.rdesc\n", "", "05 {x_max/0:2}", "division by zero");
  fails("[T]\nMatchUSB=1:?\n", "", "", "x.tablet:2: MatchUSB needs");
  fails("[T]\nMatchUSB=1:*\nMode=t.mode\n", "ModeSwitchOutput=16 02\n", "", "t.mode:1: ModeSwitchOutput needs");
  // A product too large for 64 bits is refused, not computed.
  std::string e;
  std::vector<uint8_t> bytes;
  assert_false(tablets::fill_report_descriptor("{16727141*10008888888888:4}", {}, bytes, e));
  assert_non_null(strstr(e.c_str(), "out of range"));
  // String descriptors as probe.txt lists them, and tablet facts.
  const auto sd = tablets::parse_string_descriptors("M 55 00\nS 64  12 03 00 7D\nS C8 zz\nS 1FF 01\nnoise\n");
  assert_int_equal(sd.size(), 1);
  assert_true((sd.at(0x64) == std::vector<uint8_t>{0x12, 3, 0, 0x7d}));
  std::map<std::string, int64_t> facts;
  assert_true(import::parse_tablet_facts("working_area:\n    width: 8.541\n    height: 5.338\n    resolution: 5080\n"
                                         "pen:\n    pressure_levels: 2048\n",
                                         facts, e));
  assert_int_equal(facts["x_max"], 43388);
  assert_int_equal(facts["y_max"], 27117);
  assert_int_equal(facts["pressure_max"], 2047);
  assert_int_equal(facts["resolution"], 5080);
  assert_false(import::parse_tablet_facts("- a list\n", facts, e));
}

// furrow decode prints the pad events, furrow import says it leaves them out; furrow devices
// --known names the tablets and their modes.
static void command_line(void** state) {
  (void)state;
  using furrow_test::run_furrow;
  furrow_test::RunResult r = run_furrow({"decode", digimend + "/Huion_New_1060_Plus/frame_buttons.hidrec"});
  assert_int_equal(r.status, 0);
  assert_non_null(strstr(r.out.c_str(), "\npad 0 button 1 1\n"));
  assert_non_null(strstr(r.out.c_str(), "vendor mode uclogic-v2"));
  assert_non_null(strstr(r.out.c_str(), "# 0 samples from 0 frames, 24 pad events\n"));
  r = run_furrow({"decode", digimend + "/XP-Pen_Deco_01_v2_revb/frame_buttons.hidrec"});
  assert_non_null(strstr(r.out.c_str(), "\npad 6768045 key 0x07001d 1\n"));
  r = run_furrow({"decode", "--strings", "/nonexistent", digimend + "/Huion_580/pen_coords.hidrec"});
  furrow_test::expect_one_line_error(r, "/nonexistent");
  const std::string fpen = furrow_test::group_dir() + "/frame.fpen";
  r = run_furrow({"import", digimend + "/Huion_New_1060_Plus/frame_buttons.hidrec", "-o", fpen});
  assert_int_equal(r.status, 0);
  assert_non_null(strstr(r.out.c_str(), "note: 24 pad events (the tablet's frame controls) not written"));
  Recording written;
  std::string e;
  assert_true(load_recording(fpen, written, e));
  assert_true(written.samples.empty());
  r = run_furrow({"devices", "--known"});
  assert_int_equal(r.status, 0);
  for (const char* line : {"256c:006e Huion/Gaomon tablet (UC-Logic 256c:006e)\n            modes: uclogic-v2 (string descriptor 200), "
                           "then uclogic-v1 (string descriptor 100)",
                           "28bd:0905 XP-Pen Deco01 V2\n            modes: ugee-v1 (string descriptor 100)",
                           "0543:e621 ViewSonic PD1011\n            modes: viewsonic-pd1011 (a fixed template, no switch)",
                           "5543:0081 Ugee M708", "08f2:6811 10moons 10x6", "5543:0782 UC-Logic H850S"})
    if (!strstr(r.out.c_str(), line)) print_message("missing: %s\n", line), fail();
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(every_pen_stream),   cmocka_unit_test(modes_and_ranges),
      cmocka_unit_test(frame_buttons),      cmocka_unit_test(report_rules),
      cmocka_unit_test(strip_dial_and_unplug), cmocka_unit_test(ugee_v2),
      cmocka_unit_test(tablets_forms),      cmocka_unit_test(streams_without_probe_or_known_product),
      cmocka_unit_test(command_line),
  };
  return cmocka_run_group_tests(tests, furrow_test::make_group_dir, furrow_test::remove_group_dir);
}
