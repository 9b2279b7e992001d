// hid-recorder and `libinput record` files, and format detection. The files are written here
// from the real data: real descriptors with reports packed from the text's layout, and the real
// evemu event streams in libinput record's YAML; then read back through the importers.
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "hal/import/import.hpp"
#include "tests/support/hal_input.hpp"

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow::hal;
using namespace furrow::hal::import;

static const std::string data = FURROW_SHARED_DATA;
static const std::string evemu_dir = data + "/evemu";
static const std::string hid_dir = data + "/hid";

static std::string hex_line(const std::vector<uint8_t>& bytes) {
  std::string s;
  char b[4];
  for (uint8_t v : bytes) {
    std::snprintf(b, sizeof b, " %02x", v);
    s += b;
  }
  return s;
}

// A hid-recorder file for a real descriptor, with one report per sample of a real evemu
// recording scaled into the descriptor's ranges.
struct HidRecording {
  std::string text;
  std::vector<long long> xs, ys, ps;
  std::vector<bool> tips;
};

static HidRecording make_hid_recording(const std::string& bin, const std::vector<PenSample>& motion,
                                       const PenDeviceInfo& motion_info) {
  const auto t = hal_test::parse_txt(bin.substr(0, bin.size() - 4) + ".txt");
  std::map<std::string, const hal_test::TxtElement*> el;
  int id = -1;
  for (const auto& e : t.inputs) {
    if (!e.in_stylus) continue;
    if (id < 0 && e.usage == "X" && e.page == "Desktop") id = e.report_id;
  }
  for (const auto& e : t.inputs)
    if (e.in_stylus && e.report_id == id && !el.count(e.usage)) el[e.usage] = &e;
  HidRecording r;
  r.text = "# made from " + bin + "\nD: 0\n";
  const auto desc = furrow_test::read_bytes(bin);
  r.text += "R: " + std::to_string(desc.size()) + hex_line(desc) + "\nN: test pen\nP: usb-test\nI: 3 256c 006d\n";
  int64_t t_us = 1500000;
  for (const PenSample& s : motion) {
    std::vector<uint8_t> report(t.input_bits.at(id) / 8 + 1, 0);
    auto scale = [](long long v, long long from_max, long long to_max) { return from_max > 0 ? v * to_max / from_max : 0; };
    const long long x = scale(s.x, motion_info.x.max, el["X"]->logical_max);
    const long long y = scale(s.y, motion_info.y.max, el["Y"]->logical_max);
    const long long p = scale(s.pressure, motion_info.pressure.max, el["Tip Pressure"]->logical_max);
    hal_test::pack_bits(report, el["X"]->bit_offset, el["X"]->bit_size, x);
    hal_test::pack_bits(report, el["Y"]->bit_offset, el["Y"]->bit_size, y);
    hal_test::pack_bits(report, el["Tip Pressure"]->bit_offset, el["Tip Pressure"]->bit_size, p);
    if (el.count("Tip Switch")) hal_test::pack_bits(report, el["Tip Switch"]->bit_offset, 1, s.tip_down);
    if (el.count("In Range")) hal_test::pack_bits(report, el["In Range"]->bit_offset, 1, 1);
    report.resize((t.input_bits.at(id) + 7) / 8);
    if (t.uses_report_ids) report.insert(report.begin(), uint8_t(id));
    char ts[32];
    std::snprintf(ts, sizeof ts, "%06lld.%06lld", (long long)(t_us / 1000000), (long long)(t_us % 1000000));
    r.text += std::string("E: ") + ts + " " + std::to_string(report.size()) + hex_line(report) + "\n";
    // A pad report between pen reports: not a pen report, not a sample.
    if (t.uses_report_ids && s.x % 7 == 0) r.text += std::string("E: ") + ts + " 2 e0 01\n";
    t_us += 5000;
    r.xs.push_back(x);
    r.ys.push_back(y);
    r.ps.push_back(p);
    r.tips.push_back(s.tip_down);
  }
  return r;
}

static Imported evemu_import(const std::string& name) {
  Imported im;
  std::string e;
  assert_true(import_file(evemu_dir + "/" + name, ImportOptions{}, im, e));
  return im;
}

static void hid_recorder_files(void** state) {
  (void)state;
  const Imported motion = evemu_import("Wacom_Intuos4_6x9.stylus-drag.events");
  int files = 0;
  for (const char* name : {"Huion_H1161__0003:256C:006D.0008.hid.bin", "XP-Pen_Artist_13.3_Pro__0003:28BD:091F.001B.hid.bin",
                           "ASUS_ROG_Flow_X16_GV601RE_GV601RE__0018:04F3:2FC2.000A.hid.bin",
                           "Acer_Chromebook_Spin_13__0018:2D1F:0066.0001.hid.bin"}) {
    const std::string bin = hid_dir + "/" + name;
    if (!std::filesystem::exists(bin.substr(0, bin.size() - 4) + ".txt")) continue;
    const HidRecording rec = make_hid_recording(bin, motion.recording.samples, motion.recording.info);
    if (rec.xs.empty()) continue;
    assert_int_equal(int(detect_format(rec.text)), int(Format::hid_recorder));
    Imported im;
    std::string e;
    const bool ok = import_hid_recorder(rec.text, im, e);
    if (!ok) print_message("%s: %s\n", name, e.c_str());
    assert_true(ok);
    const auto& s = im.recording.samples;
    assert_int_equal(s.size(), rec.xs.size());  // one sample per pen report, pad reports skipped
    for (size_t i = 0; i < s.size(); ++i) {
      assert_int_equal(s[i].x, rec.xs[i]);
      assert_int_equal(s[i].y, rec.ys[i]);
      assert_int_equal(s[i].pressure, rec.ps[i]);
      assert_int_equal(s[i].t_us, int64_t(i) * 5000);
    }
    assert_string_equal(im.recording.info.name.c_str(), "test pen");
    ++files;
    // The same descriptor without any report: zero samples, no error.
    const std::string head = rec.text.substr(0, rec.text.find("\nE:") + 1);
    assert_true(import_hid_recorder(head, im, e));
    assert_int_equal(im.recording.samples.size(), 0);
  }
  assert_int_equal(files, 4);
}

static void hid_recorder_errors(void** state) {
  (void)state;
  Imported im;
  std::string e;
  // A descriptor with no pen field (a vendor-only interface of a Huion tablet).
  const auto vendor = furrow_test::read_bytes(hid_dir + "/Huion_H580X__0003:256C:0064.0004.hid.bin");
  const std::string no_pen = "R: " + std::to_string(vendor.size()) + hex_line(vendor) + "\nN: vendor\nE: 0.000000 3 08 01 02\n";
  assert_false(import_hid_recorder(no_pen, im, e));
  assert_non_null(strstr(e.c_str(), "no pen field"));
  // Lengths that do not match, bad hex, garbage lines, a malformed descriptor.
  assert_false(import_hid_recorder("R: 3 05 0d\n", im, e));
  assert_false(import_hid_recorder("R: 2 05 0d\nE: 0.1 2 zz 00\n", im, e));
  assert_false(import_hid_recorder("R: 2 05 0d\nhello\n", im, e));
  assert_non_null(strstr(e.c_str(), "2: "));
  assert_false(import_hid_recorder("R: 1 b4\n", im, e));  // Pop without Push
  assert_non_null(strstr(e.c_str(), "Pop without Push"));
  assert_false(import_hid_recorder("N: no descriptor\n", im, e));
  // Truncations of a real recording: a clean result or a clean error.
  const Imported motion = evemu_import("Wacom_Intuos4_6x9.stylus-tap.events");
  const HidRecording rec = make_hid_recording(hid_dir + "/Huion_H1161__0003:256C:006D.0008.hid.bin",
                                              motion.recording.samples, motion.recording.info);
  for (size_t n = 0; n < rec.text.size(); n += 37) {
    std::string err;
    if (!import_hid_recorder(rec.text.substr(0, n), im, err)) assert_false(err.empty());
  }
}

// A real evemu stream written as `libinput record` YAML reads back to the same samples.
static std::string as_libinput_record(const std::string& events_text, const std::string& desc_text) {
  std::string y = "# libinput record\nversion: 1\nndevices: 2\nlibinput:\n  version: \"1.22.0\"\n  git: \"unknown\"\n";
  y += "system:\n  os: \"debian:12\"\n  kernel: \"6.1.0\"\n  dmi: \"dmi:bvnTest: a # b\"\ndevices:\n";
  // A pad device first: not a pen tablet, skipped.
  y += "- node: /dev/input/event4\n  evdev:\n    # Name: pad\n    name: \"Pad\"\n    id: [3, 1386, 185, 256]\n";
  y += "    codes:\n      0: [0, 1, 2] # EV_SYN\n      1: [256, 257] # EV_KEY\n    properties: []\n  events:\n";
  y += "  - evdev:\n    - [  0,      0,   1, 256,       1] # EV_KEY / BTN_0\n";
  std::string name;
  std::map<int, std::vector<long long>> abs;
  std::vector<int> keys;
  std::istringstream d(desc_text.empty() ? events_text : desc_text);
  std::string line;
  while (std::getline(d, line)) {
    if (line.rfind("N: ", 0) == 0) name = line.substr(3);
    if (line.rfind("A: ", 0) == 0) {
      std::istringstream w(line.substr(3));
      std::string code;
      long long v;
      w >> code;
      auto& vec = abs[int(std::strtol(code.c_str(), nullptr, 16))];
      while (w >> v) vec.push_back(v);
      while (vec.size() < 5) vec.push_back(0);
    }
  }
  y += "- node: /dev/input/event5\n  evdev:\n    # Name: " + name + "\n    name: \"" + name + "\"\n";
  y += "    id: [3, 1386, 185, 256]\n    codes:\n      0: [0, 1, 2, 3] # EV_SYN\n";
  y += "      1: [320, 321, 330, 331, 332] # EV_KEY\n      3: [";
  std::string sep;
  for (const auto& [c, v] : abs) y += sep + std::to_string(c), sep = ", ";
  y += "] # EV_ABS\n      4: [0]\n    absinfo:\n";
  for (const auto& [c, v] : abs)
    y += "      " + std::to_string(c) + ": [" + std::to_string(v[0]) + ", " + std::to_string(v[1]) + ", " +
         std::to_string(v[2]) + ", " + std::to_string(v[3]) + ", " + std::to_string(v[4]) + "]\n";
  y += "    properties: [0]\n  hid: [\n    0x05, 0x0d, 0x09, 0x02,\n    0xa1, 0x01\n  ]\n  udev:\n    properties:\n";
  y += "    - ID_INPUT=1\n    - ID_INPUT_TABLET=1\n  quirks:\n  events:\n  # Current time is 12:00:00\n";
  std::vector<evdev::InputEvent> events;
  std::string error;
  assert_true(parse_evemu_events(events_text, events, error));
  bool open = false;
  for (const auto& ev : events) {
    const long long us = ev.t_us - events.front().t_us;
    if (!open) {
      y += "  - evdev:\n";
      open = true;
    }
    char buf[128];
    std::snprintf(buf, sizeof buf, "    - [%3lld, %6lld, %3d, %3d, %7d] # event\n", us / 1000000, us % 1000000, int(ev.type),
                  int(ev.code), int(ev.value));
    y += buf;
    if (ev.type == 0 && ev.code == 0) {
      open = false;
      if (us % 3 == 0) y += "  - libinput:\n    - {time: 0.1, type: TABLET_TOOL_AXIS, point: [1.0, 2.0]}\n";
    }
  }
  return y;
}

// Two readings of one recording agree sample by sample: time, position, pressure and contact,
// and with `and_tool` also proximity and tool.
static void assert_same_pen_path(const std::vector<PenSample>& a, const std::vector<PenSample>& b, bool and_tool) {
  assert_int_equal(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    assert_int_equal(a[i].t_us, b[i].t_us);
    assert_int_equal(a[i].x, b[i].x);
    assert_int_equal(a[i].y, b[i].y);
    assert_int_equal(a[i].pressure, b[i].pressure);
    assert_int_equal(a[i].tip_down, b[i].tip_down);
    if (!and_tool) continue;
    assert_int_equal(a[i].in_proximity, b[i].in_proximity);
    assert_int_equal(int(a[i].tool), int(b[i].tool));
  }
}

static void libinput_record_files(void** state) {
  (void)state;
  const std::string desc = furrow_test::read_file(evemu_dir + "/Wacom_Intuos4_6x9_Pen.desc");
  for (const char* name : {"Wacom_Intuos4_6x9.stylus-drag.events", "Wacom_Intuos4_6x9.stylus-tap.events",
                           "Wacom_Cintiq_12WX.events", "UC-LOGIC_Tablet_WP5540U_Pen.events"}) {
    const std::string events = furrow_test::read_file(evemu_dir + "/" + name);
    const bool separate = std::string(name).find("Intuos4") != std::string::npos;
    const std::string yaml = as_libinput_record(events, separate ? desc : std::string{});
    assert_int_equal(int(detect_format(yaml)), int(Format::libinput_record));
    Imported li;
    std::string e;
    const bool ok = import_libinput_record(yaml, li, e);
    if (!ok) print_message("%s: %s\n", name, e.c_str());
    assert_true(ok);
    const Imported ev = evemu_import(name);
    // The same frames through the same state machine; only the key set may differ (the YAML
    // declares BTN_TOOL_PEN for every device), so compare positions and contact.
    assert_same_pen_path(li.recording.samples, ev.recording.samples, false);
    assert_true(li.recording.info.x == ev.recording.info.x);
  }
}

static void libinput_record_errors(void** state) {
  (void)state;
  Imported im;
  std::string e;
  assert_false(import_libinput_record("version: 2\ndevices:\n- node: x\n", im, e));
  assert_non_null(strstr(e.c_str(), "version 2"));
  assert_false(import_libinput_record("ndevices: 1\n", im, e));
  assert_false(import_libinput_record("version: 1\ndevices:\n- node: x\n  evdev:\n    name: \"k\"\n", im, e));
  assert_non_null(strstr(e.c_str(), "no pen tablet"));
  assert_false(import_libinput_record("version: 1\n\tdevices:\n", im, e));
  assert_false(import_libinput_record("version: 1\ndevices: [\n", im, e));
  assert_false(import_libinput_record("version: 1\ndevices: &anchor\n", im, e));
  assert_false(import_libinput_record("version: 1\ndevices:\n- node: x\n    deeper: 1\n", im, e));
  // An event that is not five numbers.
  const std::string events = furrow_test::read_file(evemu_dir + "/Wacom_Intuos4_6x9.stylus-tap.events");
  const std::string desc = furrow_test::read_file(evemu_dir + "/Wacom_Intuos4_6x9_Pen.desc");
  std::string yaml = as_libinput_record(events, desc);
  assert_true(import_libinput_record(yaml, im, e));
  std::string bad = yaml;
  bad.replace(bad.find("    - [  0,", bad.find("event5")), 11, "    - [  0, x,");
  assert_false(import_libinput_record(bad, im, e));
  assert_non_null(strstr(e.c_str(), "[sec, usec, type, code, value]"));
  // Truncated anywhere: a clean result or a clean error.
  for (size_t n = 0; n < yaml.size(); n += 53) {
    std::string err;
    if (!import_libinput_record(yaml.substr(0, n), im, err)) assert_false(err.empty());
  }
}

static void formats_detected_from_content(void** state) {
  (void)state;
  assert_int_equal(int(detect_format(furrow_test::read_file(evemu_dir + "/Wacom_Cintiq_12WX.events"))), int(Format::evemu));
  assert_int_equal(int(detect_format(furrow_test::read_file(evemu_dir + "/Wacom_Intuos4_6x9.stylus-move.events"))),
                   int(Format::evemu));
  assert_int_equal(int(detect_format(furrow_test::read_file(evemu_dir + "/Wacom_Intuos4_6x9_Pen.desc"))),
                   int(Format::evemu));
  assert_int_equal(int(detect_format("N: x\nB: 01 00\nA: 00 0 10 0 0\n")), int(Format::evemu_description));
  assert_int_equal(int(detect_format("just some text\n")), int(Format::unknown));
  // Whatever the file is called: a copy of an evemu file under a misleading name.
  const std::string copy = std::string(FURROW_BINARY_DIR) + "/hal_input_misnamed.yaml";
  furrow_test::write_text(copy, furrow_test::read_file(evemu_dir + "/UC-LOGIC_Tablet_WP5540U_Pen.events"));
  Imported im;
  std::string e;
  assert_true(import_file(copy, ImportOptions{}, im, e));
  assert_int_equal(int(im.format), int(Format::evemu));
  std::filesystem::remove(copy);
  assert_false(import_file(data + "/does-not-exist.events", ImportOptions{}, im, e));
  assert_non_null(strstr(e.c_str(), "does-not-exist.events: "));
}

// The evemu writer's output reads back to the same samples.
static void evemu_round_trip(void** state) {
  (void)state;
  for (const char* name : {"Wacom_Cintiq_12WX.events", "Wacom_Intuos4_6x9.stylus-drag.events"}) {
    const Imported a = evemu_import(name);
    const std::string text = format_evemu(a.recording);
    Imported b;
    std::string e;
    assert_true(import_evemu(text, "", b, e));
    assert_same_pen_path(b.recording.samples, a.recording.samples, true);
  }
}

// An axis whose minimum is above its maximum is the input's fault, said at its line, in every
// format that states ranges; a device that still ends up with an empty range is refused by the
// import whatever its format.
static void axis_ranges_above_their_maximum_refused(void** state) {
  (void)state;
  std::string events = furrow_test::read_file(evemu_dir + "/UC-LOGIC_Tablet_WP5540U_Pen.events");
  const std::string x_axis = "\nA: 00 0 32767 ";
  const size_t at = events.find(x_axis);
  assert_true(at != std::string::npos);
  std::string bad = events;
  bad.replace(at, x_axis.size(), "\nA: 00 40000 32767 ");
  Imported im;
  std::string e;
  assert_true(import_text(events, "", im, e));
  assert_false(import_text(bad, "", im, e));
  assert_non_null(strstr(e.c_str(), ": A: the axis's minimum is above its maximum"));

  const std::string tap = furrow_test::read_file(evemu_dir + "/Wacom_Intuos4_6x9.stylus-tap.events");
  const std::string desc = furrow_test::read_file(evemu_dir + "/Wacom_Intuos4_6x9_Pen.desc");
  std::string yaml = as_libinput_record(tap, desc);
  const std::string x_info = "      0: [0, ";
  const size_t x = yaml.find(x_info, yaml.find("absinfo:"));
  assert_true(x != std::string::npos);
  yaml.replace(x, x_info.size(), "      0: [99999999, ");
  assert_false(import_text(yaml, "", im, e));
  assert_non_null(strstr(e.c_str(), "absinfo: the axis's minimum is above its maximum"));

  // The same range reached through the description a header-only file carries.
  Imported good;
  assert_true(import_text(tap, desc, good, e));
  good.recording.info.pressure.min = good.recording.info.pressure.max + 1;
  assert_false(device_axes_problem(good.recording.info).empty());
  assert_non_null(strstr(device_axes_problem(good.recording.info).c_str(), "invalid pressure range"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(hid_recorder_files),
      cmocka_unit_test(hid_recorder_errors),
      cmocka_unit_test(libinput_record_files),
      cmocka_unit_test(libinput_record_errors),
      cmocka_unit_test(formats_detected_from_content),
      cmocka_unit_test(evemu_round_trip),
      cmocka_unit_test(axis_ranges_above_their_maximum_refused),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
