// The known-tablets data files (data/tablets/*.tablet): every file loads, the Huion H1161's
// mode fills its template into a pen with the axes of its real report descriptor, malformed files
// name file and line, and the Intuos4's tilt quirk applies through the importer.
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "hal/hid/hid.hpp"
#include "hal/import/import.hpp"
#include "hal/tablets/tablets.hpp"
#include "tests/support/files.hpp"

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow::hal;

static const std::string evemu_dir = std::string(FURROW_SHARED_DATA) + "/evemu";
static const std::string tablets_dir = std::string(FURROW_SOURCE_DIR) + "/data/tablets";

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
  const auto real = furrow_test::read_bytes(std::string(FURROW_SHARED_DATA) + "/hid/Huion_H1161__0003:256C:006D.0008.hid.bin");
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
      cmocka_unit_test(tablets_files),
      cmocka_unit_test(tilt_quirk),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
