// Stroke segmentation: strokes begin on tip-down and end on tip-up, proximity-out or a tool
// change; pressure is normalised and clamped; positions go through the pen-to-screen mapping.
// Checked on hand-built sequences, on the bundled demo and on real tablet event streams
// (evemu recordings of a Wacom Intuos4, a Cintiq 12WX and a UC-Logic tablet).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
// cmocka 1.1's header has no C++ linkage block of its own.
extern "C" {
#include <cmocka.h>
}

#include "gesture/gesture.hpp"
#include "hal/import/import.hpp"
#include "hal/replay/replay.hpp"
#include "tests/support/files.hpp"
#include "tests/support/pen_samples.hpp"

using furrow::fx;
using furrow::calib::Area;
using furrow::calib::PenToScreen;
using namespace furrow::gesture;
using namespace furrow::hal;
using furrow_test::pen_sample;
using furrow_test::read_file;

namespace {

// 0..1000 on a 1001-pixel square screen: device x lands on pixel x + 1/2, exactly.
PenDeviceInfo small_info() {
  PenDeviceInfo info;
  info.name = "small";
  info.x = {0, 1000, 10};
  info.y = {0, 1000, 10};
  info.pressure = {0, 1000, 0};
  return info;
}
const PenToScreen small_map(Area{0, 0, 1000, 1000}, 1001, 1001);

fx half_px(int v) { return fx::from_raw(v * 65536 + 32768); }

std::vector<StrokeEvent> run(StrokeSegmenter& seg, const std::vector<PenSample>& samples, bool finish = true) {
  std::vector<StrokeEvent> events;
  for (const PenSample& s : samples) {
    size_t before = events.size();
    seg.feed(s, [&](const StrokeEvent& e) { events.push_back(e); });
    assert_true(events.size() - before <= 3);
  }
  if (finish) seg.finish([&](const StrokeEvent& e) { events.push_back(e); });
  return events;
}

std::string types(const std::vector<StrokeEvent>& ev) {
  std::string s;
  for (const StrokeEvent& e : ev) s += e.type == StrokeEventType::begin ? 'B' : (e.type == StrokeEventType::point ? 'p' : 'E');
  return s;
}

void tip_down_to_tip_up_is_one_stroke(void**) {
  StrokeSegmenter seg(small_info(), small_map);
  const std::vector<PenSample> samples = {
      pen_sample(0, 100, 100, 0, true, false),      // hover
      pen_sample(5, 110, 100, 0, true, false),      // hover
      pen_sample(10, 120, 101, 250, true, true),    // down
      pen_sample(15, 130, 102, 500, true, true),
      pen_sample(20, 140, 103, 1000, true, true),
      pen_sample(25, 150, 104, 0, true, false),     // up
      pen_sample(30, 160, 105, 0, true, false),     // hover
  };
  const auto ev = run(seg, samples);
  assert_string_equal(types(ev).c_str(), "BppE");
  assert_true(ev[0].x == half_px(120) && ev[0].y == half_px(101));
  assert_true(ev[0].pressure == fx::ratio(1, 4));
  assert_int_equal(ev[0].t_us, 10);
  assert_false(ev[0].eraser);
  assert_true(ev[1].x == half_px(130) && ev[1].pressure == fx::ratio(1, 2));
  assert_true(ev[2].x == half_px(140) && ev[2].y == half_px(103) && ev[2].pressure == fx::from_int(1));
  // The end repeats the last point, with the time of the sample that ended it.
  assert_true(ev[3].x == half_px(140) && ev[3].y == half_px(103));
  assert_int_equal(ev[3].t_us, 25);
  assert_false(seg.in_stroke());
}

void proximity_out_and_tool_change_end_strokes(void**) {
  StrokeSegmenter seg(small_info(), small_map);
  const std::vector<PenSample> samples = {
      pen_sample(0, 10, 10, 300, true, true),
      pen_sample(5, 20, 10, 300, true, true),
      pen_sample(10, 30, 10, 300, false, true),  // left proximity with the tip still reported down
      pen_sample(15, 40, 10, 300, true, true),   // back: a new stroke
      pen_sample(20, 50, 10, 300, true, true, PenTool::eraser),  // flipped to the eraser while down
      pen_sample(25, 60, 10, 300, true, true, PenTool::eraser),
      pen_sample(30, 70, 10, 300, true, true, PenTool::none),    // unknown tool: same stroke
      pen_sample(35, 80, 10, 300, true, true, PenTool::pen),     // back to the pen
  };
  const auto ev = run(seg, samples);
  assert_string_equal(types(ev).c_str(), "BpEBEBppEBE");
  assert_int_equal(ev[2].t_us, 10);
  assert_true(ev[2].x == half_px(20));
  assert_true(ev[3].x == half_px(40) && !ev[3].eraser);
  assert_true(ev[4].x == half_px(40) && !ev[4].eraser);
  assert_true(ev[5].x == half_px(50) && ev[5].eraser);  // the eraser stroke is flagged
  assert_true(ev[6].eraser && ev[7].eraser && ev[8].eraser);
  assert_true(ev[7].x == half_px(70));
  assert_true(ev[9].x == half_px(80) && !ev[9].eraser);
  // finish() closed the last stroke, at its last point and time.
  assert_true(ev[10].type == StrokeEventType::end && ev[10].x == half_px(80));
  assert_int_equal(ev[10].t_us, 35);
}

void pressure_is_normalised_and_clamped(void**) {
  PenDeviceInfo info = small_info();
  info.pressure = {100, 1123, 0};
  StrokeSegmenter seg(info, small_map);
  const std::vector<PenSample> samples = {
      pen_sample(0, 1, 1, 100, true, true),   // the minimum is 0
      pen_sample(1, 2, 1, 1123, true, true),  // the maximum is 1
      pen_sample(2, 3, 1, 612, true, true),   // in between, rounded to nearest
      pen_sample(3, 4, 1, 50, true, true),    // below the range
      pen_sample(4, 5, 1, 99999, true, true), // above it
  };
  const auto ev = run(seg, samples);
  assert_true(ev[0].pressure == fx{});
  assert_true(ev[1].pressure == fx::from_int(1));
  assert_int_equal(ev[2].pressure.raw, int32_t(std::lround(512.0 / 1023.0 * 65536.0)));
  assert_true(ev[3].pressure == fx{});
  assert_true(ev[4].pressure == fx::from_int(1));

  // A device without a pressure axis presses with 1.
  info.pressure = {0, 0, 0};
  StrokeSegmenter flat(info, small_map);
  const auto ev2 = run(flat, {pen_sample(0, 1, 1, 0, true, true)});
  assert_true(ev2[0].pressure == fx::from_int(1));
}

void duplicate_points_are_dropped(void**) {
  StrokeSegmenter seg(small_info(), small_map);
  const auto ev = run(seg, {
                               pen_sample(0, 5, 5, 500, true, true),
                               pen_sample(1, 5, 5, 500, true, true),  // same: dropped
                               pen_sample(2, 5, 5, 600, true, true),  // pressing harder: kept
                               pen_sample(3, 5, 5, 600, true, true),  // dropped
                               pen_sample(4, 6, 5, 600, true, true),  // moved: kept
                           });
  assert_string_equal(types(ev).c_str(), "BppE");
  assert_true(ev[1].pressure == fx::ratio(3, 5));
  assert_true(ev[2].x == half_px(6));
}

void finish_without_a_stroke_does_nothing(void**) {
  StrokeSegmenter seg(small_info(), small_map);
  int n = 0;
  seg.finish([&](const StrokeEvent&) { ++n; });
  assert_int_equal(n, 0);
  seg.feed(pen_sample(0, 1, 1, 1, true, true), [&](const StrokeEvent&) { ++n; });
  assert_true(seg.in_stroke());
  seg.finish([&](const StrokeEvent&) { ++n; });
  seg.finish([&](const StrokeEvent&) { ++n; });  // only once
  assert_int_equal(n, 2);
  assert_false(seg.in_stroke());
}

void positions_go_through_the_mapping(void**) {
  PenDeviceInfo info = small_info();
  const PenToScreen rotated(full_area(info), 1001, 1001, furrow::calib::Rotation::half);
  StrokeSegmenter seg(info, rotated);
  const auto ev = run(seg, {pen_sample(0, 0, 0, 500, true, true), pen_sample(1, 1000, 250, 500, true, true)});
  assert_true(ev[0].x == half_px(1000) && ev[0].y == half_px(1000));
  assert_true(ev[1].x == half_px(0) && ev[1].y == half_px(750));
}

// Checks that events form well-nested strokes and returns how many there are.
int check_strokes(const std::vector<StrokeEvent>& ev, int* eraser_strokes = nullptr) {
  int strokes = 0, erasers = 0;
  bool open = false;
  for (const StrokeEvent& e : ev) {
    assert_true(e.pressure >= fx{} && e.pressure <= fx::from_int(1));
    switch (e.type) {
      case StrokeEventType::begin:
        assert_false(open);
        open = true;
        ++strokes;
        erasers += e.eraser;
        break;
      case StrokeEventType::point: assert_true(open); break;
      case StrokeEventType::end:
        assert_true(open);
        open = false;
        break;
    }
  }
  assert_false(open);
  if (eraser_strokes) *eraser_strokes = erasers;
  return strokes;
}

// The demo: as many strokes as runs of tip-down sample lines, counted on the text itself.
void demo_strokes_match_its_tip_down_runs(void**) {
  const std::string path = std::string(FURROW_SOURCE_DIR) + "/data/demo.fpen";
  std::istringstream text(read_file(path));
  std::string line;
  int runs = 0;
  bool in_samples = false, down = false;
  while (std::getline(text, line)) {
    if (line == "samples") in_samples = true;
    if (!in_samples || line.empty() || line[0] == '#' || line == "samples") continue;
    const std::string flags = line.substr(line.rfind(' ') + 1);
    const bool d = flags.find('d') != std::string::npos && flags.find('r') != std::string::npos;
    if (d && !down) ++runs;
    down = d;
  }
  assert_true(runs >= 8);

  Recording r;
  std::string error;
  assert_true(load_recording(path, r, error));
  // The kiosk's usual screen, and the default model's place on it: a centred object about
  // 85% of the shorter side across. Every stroke point should land well inside it.
  const int screens[3][2] = {{1920, 1080}, {1280, 1024}, {1024, 768}};
  for (const auto& wh : screens) {
    const PenToScreen map(full_area(r.info), wh[0], wh[1]);
    StrokeSegmenter seg(r.info, map);
    const auto ev = run(seg, r.samples);
    assert_int_equal(check_strokes(ev), runs);
    const double radius = 0.85 * std::min(wh[0], wh[1]) / 2;
    for (const StrokeEvent& e : ev) {
      const double dx = e.x.raw / 65536.0 - wh[0] / 2.0, dy = e.y.raw / 65536.0 - wh[1] / 2.0;
      assert_true(std::sqrt(dx * dx + dy * dy) < 0.8 * radius);
    }
  }
}

// ------------------------------------------------------------------------------------------
// Real tablet streams (evemu text: "A: code min max fuzz flat resolution" axis lines, read
// here, and "E: sec.usec type code value" events, read by the importer's reader). Turned into
// samples here the way an evdev backend would, then written as a recording, read back and
// segmented.

struct EvemuPen {
  PenDeviceInfo info;
  std::vector<PenSample> samples;
  int touches = 0;         // BTN_TOUCH presses
  int eraser_touches = 0;  // of those, with the eraser end
};

void read_axes(const std::string& text, PenDeviceInfo& info) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("N: ", 0) == 0) info.name = line.substr(3);
    if (line.rfind("A: ", 0) != 0) continue;
    unsigned code;
    int min, max, fuzz, flat, res;
    if (std::sscanf(line.c_str(), "A: %x %d %d %d %d %d", &code, &min, &max, &fuzz, &flat, &res) != 6) continue;
    // evdev gives tilt resolution in units per radian; PenDeviceInfo wants units per degree.
    const int per_degree = int(std::lround(res * M_PI / 180.0));
    switch (code) {
      case 0x00: info.x = {min, max, res}; break;
      case 0x01: info.y = {min, max, res}; break;
      case 0x18: info.pressure = {min, max, res}; break;
      case 0x1a: info.tilt_x = {min, max, per_degree}; break;
      case 0x1b: info.tilt_y = {min, max, per_degree}; break;
      default: break;
    }
  }
}

int32_t clamp_to(long v, const AxisRange& a) { return int32_t(v < a.min ? a.min : (v > a.max ? a.max : v)); }

EvemuPen load_evemu(const std::string& events_path, const std::string& desc_path) {
  EvemuPen pen;
  const std::string events = read_file(events_path);
  read_axes(desc_path.empty() ? events : read_file(desc_path), pen.info);
  assert_true(pen.info.x.max > 0 && pen.info.pressure.max > 0);
  // A stream that never reports the tool started with the pen already in range.
  const bool reports_tool = events.find(" 0001 0140 ") != std::string::npos || events.find(" 0001 0141 ") != std::string::npos;
  bool pen_in = !reports_tool, rubber_in = false, touch = false, pressed = false;
  long x = 0, y = 0, p = 0, tx = 0, ty = 0;
  uint32_t buttons = 0;
  std::vector<evdev::InputEvent> stream;
  std::string error;
  assert_true(import::parse_evemu_events(events, stream, error));
  for (const evdev::InputEvent& e : stream) {
    const unsigned type = e.type, code = e.code;
    const long value = e.value;
    if (type == 3) {
      if (code == 0x00) x = value;
      if (code == 0x01) y = value;
      if (code == 0x18) p = value;
      if (code == 0x1a) tx = value;
      if (code == 0x1b) ty = value;
    } else if (type == 1) {
      if (code == 0x140) pen_in = value != 0;
      if (code == 0x141) rubber_in = value != 0;
      if (code == 0x14a) {
        touch = value != 0;
        if (touch) pressed = true;
      }
      if (code == 0x14b) buttons = value ? buttons | button_stylus : buttons & ~button_stylus;
      if (code == 0x14c) buttons = value ? buttons | button_stylus2 : buttons & ~button_stylus2;
    } else if (type == 0 && code == 0) {
      PenSample s;
      s.t_us = e.t_us;
      s.x = clamp_to(x, pen.info.x);
      s.y = clamp_to(y, pen.info.y);
      s.pressure = clamp_to(p, pen.info.pressure);
      s.tilt_x = clamp_to(tx, pen.info.tilt_x);
      s.tilt_y = clamp_to(ty, pen.info.tilt_y);
      s.tool = rubber_in ? PenTool::eraser : (pen_in ? PenTool::pen : PenTool::none);
      s.in_proximity = pen_in || rubber_in;
      s.tip_down = touch;
      s.buttons = buttons;
      if (pressed) {
        ++pen.touches;
        pen.eraser_touches += rubber_in;
        pressed = false;
      }
      pen.samples.push_back(s);
    }
  }
  return pen;
}

void real_tablet_streams(void**) {
  const std::string dir = std::string(FURROW_SHARED_DATA) + "/evemu/";
  struct Stream {
    const char* events;
    const char* desc;
    int touches, erasers;  // read off the event files by eye, as a check on load_evemu
  };
  const Stream streams[] = {
      {"Wacom_Intuos4_6x9.stylus-drag.events", "Wacom_Intuos4_6x9_Pen.desc", 1, 0},
      {"Wacom_Intuos4_6x9.stylus-move.events", "Wacom_Intuos4_6x9_Pen.desc", 0, 0},
      {"Wacom_Intuos4_6x9.stylus-tap.events", "Wacom_Intuos4_6x9_Pen.desc", 1, 0},
      {"Wacom_Cintiq_12WX.events", "", 2, 1},
      {"UC-LOGIC_Tablet_WP5540U_Pen.events", "", 1, 0},
  };
  const std::string tmp = furrow_test::make_temp_dir("test-gesture");
  for (const Stream& st : streams) {
    const EvemuPen pen = load_evemu(dir + st.events, st.desc[0] ? dir + st.desc : "");
    assert_true(pen.samples.size() > 50);
    assert_int_equal(pen.touches, st.touches);
    assert_int_equal(pen.eraser_touches, st.erasers);

    // Through a recording file and back, unchanged.
    const std::string path = tmp + "/real.fpen";
    RecordingWriter w;
    std::string error;
    assert_true(w.open(path, pen.info, error));
    for (const PenSample& s : pen.samples) assert_true(w.write(s));
    assert_true(w.close(error));
    Recording r;
    if (!load_recording(path, r, error)) {
      print_error("%s: %s\n", st.events, error.c_str());
      fail();
    }
    assert_true(r.info == pen.info);
    assert_int_equal(r.samples.size(), pen.samples.size());
    for (size_t i = 0; i < r.samples.size(); ++i) assert_true(r.samples[i] == pen.samples[i]);

    // One stroke per touch, the eraser's flagged.
    const PenToScreen map(full_area(r.info), 1920, 1080);
    StrokeSegmenter seg(r.info, map);
    int erasers = 0;
    const auto ev = run(seg, r.samples);
    assert_int_equal(check_strokes(ev, &erasers), pen.touches);
    assert_int_equal(erasers, pen.eraser_touches);
  }
  furrow_test::remove_tree(tmp);
}


// Frame controls bound to actions: forms and one-line errors, then the Huion New 1060 Plus's
// real frame buttons (each pressed once, in order) played through the replay.
void pad_actions_bind_frame_controls(void**) {
  PadActions a;
  std::string e;
  assert_true(PadActions::parse("", a, e));
  assert_true(a.empty());
  assert_true(PadActions::parse("button:3=clear,key:0x07001d=clear,dial:1-=clear,strip:2=clear,button:4=none", a, e));
  assert_false(a.empty());
  assert_true(a.action_for({0, PadControl::button, 3, 1}) == PadAction::clear);
  assert_true(a.action_for({0, PadControl::button, 3, 0}) == PadAction::none);  // released
  assert_true(a.action_for({0, PadControl::button, 4, 1}) == PadAction::none);
  assert_true(a.action_for({0, PadControl::button, 2, 1}) == PadAction::none);
  assert_true(a.action_for({0, PadControl::key, 0x07001d, 1}) == PadAction::clear);
  assert_true(a.action_for({0, PadControl::dial, 1, -2}) == PadAction::clear);
  assert_true(a.action_for({0, PadControl::dial, 1, 1}) == PadAction::none);  // the other way
  assert_true(a.action_for({0, PadControl::strip, 2, 17}) == PadAction::clear);
  assert_true(a.action_for({0, PadControl::strip, 2, 0}) == PadAction::none);  // let go
  PadActions history;
  assert_true(PadActions::parse("button:1=undo,button:2=redo,dial:1+=undo", history, e));
  assert_true(history.action_for({0, PadControl::button, 1, 1}) == PadAction::undo);
  assert_true(history.action_for({0, PadControl::button, 2, 1}) == PadAction::redo);
  assert_true(history.action_for({0, PadControl::dial, 1, 3}) == PadAction::undo);
  for (const char* bad : {"button:3", "button:0=clear", "button:x=clear", "dial:1=clear", "key:7001d=clear",
                          "wheel:1=clear", "button:3=undo!", "button:3=clear,", ",button:3=clear"}) {
    PadActions kept = a;
    if (PadActions::parse(bad, kept, e)) fail_msg("'%s' was accepted", bad);
    assert_true(e.find('\n') == std::string::npos && e.front() == '\'');
    assert_true(kept.action_for({0, PadControl::button, 3, 1}) == PadAction::clear);  // unchanged
  }

  tablets::Database db;
  assert_true(db.load_directory(std::string(FURROW_SOURCE_DIR) + "/data/tablets", e));
  import::ImportOptions o;
  o.tablets = &db;
  import::Imported im;
  assert_true(import::import_file(std::string(FURROW_SHARED_DATA) + "/digimend/Huion_New_1060_Plus/frame_buttons.hidrec", o,
                                  im, e));
  auto source = make_replay_source(std::move(im.recording), ReplayPace::fast);
  std::vector<PenSample> samples;
  std::vector<PadEvent> pad;
  while (source->read(samples, 0) == SourceState::active) {
  }
  source->read_pad(pad);
  assert_int_equal(pad.size(), 24);
  assert_true(PadActions::parse("button:3=clear,button:12=clear", a, e));
  std::vector<uint32_t> acted;
  for (const PadEvent& p : pad)
    if (a.action_for(p) == PadAction::clear) acted.push_back(p.number);
  assert_int_equal(acted.size(), 2);
  assert_int_equal(acted[0], 3);
  assert_int_equal(acted[1], 12);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(tip_down_to_tip_up_is_one_stroke),
      cmocka_unit_test(proximity_out_and_tool_change_end_strokes),
      cmocka_unit_test(pressure_is_normalised_and_clamped),
      cmocka_unit_test(duplicate_points_are_dropped),
      cmocka_unit_test(finish_without_a_stroke_does_nothing),
      cmocka_unit_test(positions_go_through_the_mapping),
      cmocka_unit_test(demo_strokes_match_its_tip_down_runs),
      cmocka_unit_test(real_tablet_streams),
      cmocka_unit_test(pad_actions_bind_frame_controls),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
