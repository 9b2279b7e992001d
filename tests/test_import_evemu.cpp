// evemu recordings of real Wacom and UC-Logic tablets (shared/data/evemu) through the importer and
// the evdev tablet state machine, checked against facts worked out from the files' own lines.
#include <cstring>
#include <string>
#include <vector>

#include "hal/evdev/evdev.hpp"
#include "hal/import/import.hpp"
#include "tests/support/evemu.hpp"

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow::hal;
using namespace furrow::hal::import;

static const std::string evemu_dir = std::string(FURROW_SHARED_DATA) + "/evemu";
static const std::string intuos_desc = evemu_dir + "/Wacom_Intuos4_6x9_Pen.desc";

// The description that goes with each events file (SOURCES.md): inline, or the Intuos4 .desc.
static std::string description_for(const std::string& events) {
  return events.find("Wacom_Intuos4_6x9.") != std::string::npos ? furrow_test::read_file(intuos_desc) : std::string{};
}

static void every_recording_decodes(void** state) {
  (void)state;
  const auto files = furrow_test::files_with_suffix(evemu_dir, ".events");
  assert_int_equal(files.size(), 5);
  for (const std::string& path : files) {
    const std::string text = furrow_test::read_file(path);
    const std::string desc = description_for(path);
    const furrow_test::EvemuFacts facts = furrow_test::evemu_facts(text, desc);

    // Through import_file, which finds the .desc beside the Intuos4 event files by itself.
    Imported im;
    std::string error;
    const bool ok = import_file(path, ImportOptions{}, im, error);
    if (!ok) print_message("%s\n", error.c_str());
    assert_true(ok);
    assert_int_equal(int(im.format), int(Format::evemu));
    const auto& s = im.recording.samples;
    print_message("%s: %zu samples, %d pen frames, %d down, %d up\n", path.c_str(), s.size(),
                  facts.frames_with_pen_state, facts.touch_down, facts.touch_up);
    assert_int_equal(s.size(), facts.frames_with_pen_state);

    // The same with the description handed over explicitly.
    Imported direct;
    assert_true(import_evemu(text, desc, direct, error));
    assert_true(direct.recording.samples == s);

    // Values stay within the absinfo the file declares.
    const auto ax = facts.absinfo.at(0x00), ay = facts.absinfo.at(0x01), ap = facts.absinfo.at(0x18);
    assert_int_equal(im.recording.info.x.max, ax.second);
    assert_int_equal(im.recording.info.y.max, ay.second);
    assert_int_equal(im.recording.info.pressure.max, ap.second);
    int downs = 0, ups = 0;
    bool tip = false;
    int64_t last_t = 0;
    for (const PenSample& p : s) {
      assert_in_range(p.x, ax.first, ax.second);
      assert_in_range(p.y, ay.first, ay.second);
      assert_in_range(p.pressure, ap.first, ap.second);
      assert_true(p.t_us >= last_t);
      last_t = p.t_us;
      if (p.tip_down && !tip) ++downs;
      if (!p.tip_down && tip) ++ups;
      tip = p.tip_down;
      if (p.tip_down) assert_true(p.in_proximity);
    }
    // Pen-down and pen-up counts match the BTN_TOUCH transitions in the file.
    assert_int_equal(downs, facts.touch_down);
    assert_int_equal(ups, facts.touch_up);
    assert_int_equal(s.front().t_us, 0);
  }
}

static void tools_and_proximity(void** state) {
  (void)state;
  Imported im;
  std::string error;
  // The Cintiq recording flips the pen over: the eraser comes into proximity and touches.
  assert_true(import_file(evemu_dir + "/Wacom_Cintiq_12WX.events", ImportOptions{}, im, error));
  int eraser_down = 0, pen_down = 0;
  for (const PenSample& p : im.recording.samples) {
    if (p.tip_down && p.tool == PenTool::eraser) ++eraser_down;
    if (p.tip_down && p.tool == PenTool::pen) ++pen_down;
  }
  assert_true(eraser_down > 0);
  assert_true(pen_down > 0);
  // The tap recording ends with BTN_TOOL_PEN 0: the last sample is out of proximity, at the
  // last position (the driver's zeroed axes in that frame are not a position).
  assert_true(import_file(evemu_dir + "/Wacom_Intuos4_6x9.stylus-tap.events", ImportOptions{}, im, error));
  const auto& s = im.recording.samples;
  assert_false(s.back().in_proximity);
  assert_int_equal(int(s.back().tool), int(PenTool::none));
  assert_int_equal(s.back().x, s[s.size() - 2].x);
  assert_true(s.back().x != 0);
  // The UC-Logic tablet has no tool keys: in proximity while events come.
  assert_true(import_file(evemu_dir + "/UC-LOGIC_Tablet_WP5540U_Pen.events", ImportOptions{}, im, error));
  for (const PenSample& p : im.recording.samples) assert_true(p.in_proximity);
  assert_false(im.notes.empty());
}

// The E: lines as events: file order, times as recorded, hex type and code, a trailing comment
// ignored; a bad line is an error naming its line.
static void events_as_recorded(void** state) {
  (void)state;
  std::vector<evdev::InputEvent> ev;
  std::string error;
  assert_true(parse_evemu_events("# EVEMU 1.3\nN: pen\nE: 12.000500 0003 0000 1234\nE: 12.000500 0000 0000 0\n"
                                 "E: 13.1 0001 014a -1\t# BTN_TOUCH\n",
                                 ev, error));
  assert_int_equal(ev.size(), 3);
  assert_int_equal(ev[0].t_us, 12000500);
  assert_int_equal(ev[0].type, 3);
  assert_int_equal(ev[0].code, 0);
  assert_int_equal(ev[0].value, 1234);
  assert_int_equal(ev[1].t_us, 12000500);
  assert_int_equal(ev[1].type, 0);
  assert_int_equal(ev[2].t_us, 13100000);
  assert_int_equal(ev[2].type, 1);
  assert_int_equal(ev[2].code, 0x14a);
  assert_int_equal(ev[2].value, -1);
  // A real recording: one event per E: line, in time order, ending on a SYN_REPORT.
  const std::string text = furrow_test::read_file(evemu_dir + "/Wacom_Cintiq_12WX.events");
  assert_true(parse_evemu_events(text, ev, error));
  size_t lines = text.rfind("E:", 0) == 0;
  for (size_t at = text.find("\nE:"); at != std::string::npos; at = text.find("\nE:", at + 1)) ++lines;
  assert_int_equal(ev.size(), lines);
  for (size_t i = 1; i < ev.size(); ++i) assert_true(ev[i].t_us >= ev[i - 1].t_us);
  assert_true(ev.back().type == 0 && ev.back().code == 0);
  assert_false(parse_evemu_events("E: 1.0 0003 0000 5\nE: 1.1 0003 0000\n", ev, error));
  assert_non_null(strstr(error.c_str(), "2: E: needs"));
}

// Unplugged mid-stroke: the state machine ends the stroke with a synthesized pen-up.
static void unplug_mid_stroke(void** state) {
  (void)state;
  evdev::DeviceDescription d;
  std::string error;
  assert_true(parse_evemu_description(furrow_test::read_file(intuos_desc), d, error));
  assert_true(evdev::is_pen_tablet(d));
  std::vector<evdev::InputEvent> events;
  assert_true(parse_evemu_events(furrow_test::read_file(evemu_dir + "/Wacom_Intuos4_6x9.stylus-drag.events"), events, error));
  evdev::TabletState t(d);
  PenSample s, last;
  for (size_t i = 0; i < events.size(); ++i) {
    if (t.feed(events[i], s)) last = s;
    if (last.tip_down && i > events.size() / 2) break;
  }
  assert_true(last.tip_down);
  PenSample up;
  assert_true(t.lost(last.t_us + 5000, up));
  assert_false(up.tip_down);
  assert_false(up.in_proximity);
  assert_int_equal(up.x, last.x);
  assert_int_equal(up.t_us, last.t_us + 5000);
  // Nothing more to end the second time.
  assert_false(t.lost(last.t_us + 6000, up));
}

// A SYN_DROPPED in the middle of a frame discards that frame (the kernel's rule: everything up
// to the next SYN_REPORT is unreliable); the frames after it decode as before.
static void syn_dropped_discards_the_frame(void** state) {
  (void)state;
  const std::string path = evemu_dir + "/Wacom_Intuos4_6x9.stylus-move.events";
  std::string text = furrow_test::read_file(path);
  const std::string desc = furrow_test::read_file(intuos_desc);
  const int frames = furrow_test::evemu_facts(text, desc).frames_with_pen_state;
  // Insert a SYN_DROPPED after the first event of the 100th frame.
  size_t pos = 0;
  for (int syn = 0; syn < 99; ++syn) pos = text.find(" 0000 0000 ", pos) + 1;
  pos = text.find('\n', text.find("\nE:", pos) + 1) + 1;
  text.insert(pos, "E: 1364787605.000000 0000 0003 0\n");
  Imported im;
  std::string error;
  assert_true(import_evemu(text, desc, im, error));
  assert_int_equal(im.recording.samples.size(), frames - 1);
  assert_int_equal(im.dropped_frames, 1);
}

static void malformed_recordings(void** state) {
  (void)state;
  const std::string desc = furrow_test::read_file(intuos_desc);
  const std::string good = furrow_test::read_file(evemu_dir + "/Wacom_Intuos4_6x9.stylus-tap.events");
  Imported im;
  std::string e;
  // Garbage lines, with the line number in the message.
  assert_false(import_evemu(good + "this is not evemu\n", desc, im, e));
  assert_non_null(strstr(e.c_str(), "not an evemu line"));
  assert_true(e[0] >= '1' && e[0] <= '9');
  assert_false(import_evemu("E: 0.1 0003 0000\n", desc, im, e));
  assert_false(import_evemu("E: x.1 0003 0000 5\n", desc, im, e));
  assert_false(import_evemu("E: 0.1 zz 0000 5\n", desc, im, e));
  assert_false(import_evemu("A: 00 0 banana 0 0\n", "", im, e));
  assert_false(import_evemu("B: 99 00\n", "", im, e));
  // Events without any description.
  assert_false(import_evemu(good, "", im, e));
  assert_non_null(strstr(e.c_str(), "description"));
  // A description of something that is not a pen tablet (a keyboard: keys only).
  assert_false(import_evemu(good, "N: kbd\nI: 0003 0001 0001 0001\nB: 01 fe ff ff ff 00 00 00 00\n", im, e));
  assert_non_null(strstr(e.c_str(), "not a pen tablet"));
  // Truncated anywhere: a clean result or a clean error, never a crash.
  for (size_t n = 0; n < good.size(); n += 61) {
    std::string err;
    Imported part;
    if (!import_evemu(good.substr(0, n), desc, part, err)) assert_false(err.empty());
  }
  // Byte garbage inside lines.
  std::string noisy = good;
  for (size_t i = 7; i < noisy.size(); i += 331) noisy[i] = char(0x80 + i % 100);
  assert_false(import_evemu(noisy, desc, im, e));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(every_recording_decodes),
      cmocka_unit_test(tools_and_proximity),
      cmocka_unit_test(events_as_recorded),
      cmocka_unit_test(unplug_mid_stroke),
      cmocka_unit_test(syn_dropped_discards_the_frame),
      cmocka_unit_test(malformed_recordings),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
