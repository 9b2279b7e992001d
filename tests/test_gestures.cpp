// Gestures (gesture::PenGestures): the 1€ filter in fixed point against its formula, replays
// bit-identical however they are paced, taps / strokes / long presses with thresholds in
// millimetres, buttons, the eraser and proximity, on hand-built sequences and on the real
// recordings in shared/data (the Intuos4 tap recording is taps, its drag recording a stroke, the
// Cintiq's eraser end, the UC-Logic tablets' barrel buttons), and the smoothing's goal on them:
// jitter down at least 3x with at most one sample period of lag at drawing speed.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "gesture/gesture.hpp"
#include "hal/input/input.hpp"
#include "hal/replay/replay.hpp"
#include "hal/tablets/tablets.hpp"
#include "tests/support/evemu.hpp"
#include "tests/support/files.hpp"
#include "tests/support/pen_metrics.hpp"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow;
using namespace furrow::gesture;

namespace {

const std::string data_dir = FURROW_SHARED_DATA;

hal::Recording load(const std::string& path) {
  hal::Recording r;
  std::string e;
  if (!hal::input::load_foreign_recording(path, r, e)) fail_msg("%s", e.c_str());
  return r;
}

std::vector<GestureEvent> events_of(const hal::Recording& r, const GestureFilters& f = {}, const GestureParams& p = {}) {
  const calib::PenToScreen map(full_area(r.info), 1920, 1080);
  PenGestures g(r.info, map, f, p);
  std::vector<GestureEvent> out;
  for (const hal::PenSample& s : r.samples) g.feed(s, [&](const GestureEvent& e) { out.push_back(e); });
  g.finish([&](const GestureEvent& e) { out.push_back(e); });
  return out;
}

int count(const std::vector<GestureEvent>& ev, GestureType t) {
  int n = 0;
  for (const GestureEvent& e : ev) n += e.type == t;
  return n;
}

bool same(const GestureEvent& a, const GestureEvent& b) {
  return a.type == b.type && a.at.x == b.at.x && a.at.y == b.at.y && a.at.pressure == b.at.pressure &&
         a.at.tilt_x == b.at.tilt_x && a.at.tilt_y == b.at.tilt_y && a.at.t_us == b.at.t_us && a.tool == b.tool &&
         a.button == b.button && a.buttons == b.buttons;
}

// ------------------------------------------------------------------------------ the filter

void smoothing_factor_matches_the_formula(void**) {
  for (double fc : {0.25, 1.0, 4.0, 30.0, 250.0})
    for (int64_t dt : {1000, 4000, 5000, 8000, 100000}) {
      const double r = 2 * M_PI * fc * double(dt) / 1e6;
      const double want = r / (1 + r);
      const double got = double(smoothing_factor(fx::from_floating(fc), dt));
      if (std::fabs(got - want) > 3.0 / 65536) fail_msg("fc %g dt %lld: %g, want %g", fc, (long long)dt, got, want);
    }
  assert_int_equal(smoothing_factor(fx{}, 5000).raw, 0);
  assert_int_equal(smoothing_factor(fx::from_int(1), 0).raw, 0);
}

void parameters_are_exact(void**) {
  const OneEuroParams p = OneEuroParams::from(hal::OneEuroSetting{true, 1500000, 7000, 4000000});
  assert_true(p.on);
  assert_int_equal(p.min_cutoff.raw, 98304);
  assert_int_equal(p.beta.raw, 459);  // 0.007 * 65536 = 458.75
  assert_int_equal(p.d_cutoff.raw, 4 * 65536);
  hal::PenFilters chosen;
  chosen.pressure = hal::OneEuroSetting{};
  const GestureFilters f = GestureFilters::resolve(chosen);
  assert_true(f.position.on && f.position.beta == default_position_filter().beta);
  assert_false(f.pressure.on);
}

void filter_behaves(void**) {
  const OneEuroParams fixed{true, fx::from_int(2), fx{}, fx::from_int(1)};  // beta 0: an exponential filter
  // Off passes values through; the first sample passes and a still pen stays exactly still.
  OneEuroFilter off(OneEuroParams{}, 1);
  fx v[2] = {fx::from_int(7), fx{}};
  off.filter(v, 0);
  off.filter(v, 5000);
  assert_true(v[0] == fx::from_int(7));
  OneEuroFilter still(fixed, 2);
  for (int i = 0; i < 50; ++i) {
    fx p[2] = {fx::from_int(100), fx::from_int(-3)};
    still.filter(p, i * 5000);
    assert_true(p[0] == fx::from_int(100) && p[1] == fx::from_int(-3));
  }
  // A step: approached, the first-order way (each sample closes alpha of the gap).
  OneEuroFilter step(fixed, 1);
  fx s[1] = {fx{}};
  step.filter(s, 0);
  const double alpha = double(smoothing_factor(fixed.min_cutoff, 5000));
  double expect = 0;
  for (int i = 1; i <= 40; ++i) {
    s[0] = fx::from_int(10);
    step.filter(s, i * 5000);
    expect += (10 - expect) * alpha;
    assert_true(std::fabs(double(s[0]) - expect) < 1e-3);
  }
  // On a ramp the speed raises the cutoff: with beta the lag is far smaller.
  const auto lag_on_ramp = [](fx beta) {
    OneEuroFilter f(OneEuroParams{true, fx::from_int(1), beta, fx::from_int(4)}, 1);
    fx x[1];
    for (int i = 0; i <= 200; ++i) {
      x[0] = fx::from_int(i) / 2;  // 100 units/s
      f.filter(x, i * 5000);
    }
    return 100.0 - double(x[0]);
  };
  const double slow = lag_on_ramp(fx{}), quick = lag_on_ramp(fx::ratio(2, 5));
  assert_true(slow > 10 && quick < slow / 10);
  // After a pause longer than max_gap_us the filter starts over at the new value.
  OneEuroFilter gap(fixed, 1);
  fx g[1] = {fx{}};
  gap.filter(g, 0);
  g[0] = fx::from_int(50);
  gap.filter(g, OneEuroFilter::max_gap_us + 1);
  assert_true(g[0] == fx::from_int(50));
}

// A recording replayed realtime in small reads on a ragged clock, or all at once, gives the
// same events to the bit: time is the samples' own.
void replays_are_bit_identical(void**) {
  const hal::Recording r = load(data_dir + "/evemu/Wacom_Intuos4_6x9.stylus-drag.events");
  const std::vector<GestureEvent> all_at_once = events_of(r);
  assert_true(all_at_once.size() > 100);
  hal::ReplayOptions paced;
  paced.pace = hal::ReplayPace::realtime;
  paced.max_samples_per_read = 3;
  std::unique_ptr<hal::PenSource> src = hal::make_replay_source(r, paced);
  const calib::PenToScreen map(full_area(r.info), 1920, 1080);
  PenGestures g(r.info, map);
  std::vector<GestureEvent> ev;
  std::vector<hal::PenSample> buf;
  int64_t now = 1000;
  for (int turn = 0; turn < 100000; ++turn) {
    buf.clear();
    const hal::SourceState st = src->read(buf, now);
    for (const hal::PenSample& s : buf) g.feed(s, [&](const GestureEvent& e) { ev.push_back(e); });
    if (st == hal::SourceState::finished) break;
    now += 1000 + (turn * 7919) % 23000;  // anything from 1 to 24 ms a turn
  }
  g.finish([&](const GestureEvent& e) { ev.push_back(e); });
  assert_int_equal(ev.size(), all_at_once.size());
  for (size_t i = 0; i < ev.size(); ++i) assert_true(same(ev[i], all_at_once[i]));
}

// ------------------------------------------------------------------- gestures, by hand

hal::PenDeviceInfo tablet(int32_t units_per_mm) {
  hal::PenDeviceInfo info;
  info.name = "hand";
  info.x = {0, 20000, units_per_mm};
  info.y = {0, 10000, units_per_mm};
  info.pressure = {0, 1000, 0};
  info.tilt_x = {-60, 60, 2};
  info.tilt_y = {-60, 60, 2};
  return info;
}

hal::PenSample at(int64_t t_ms, int32_t x, int32_t y, bool tip, uint32_t buttons = 0, hal::PenTool tool = hal::PenTool::pen) {
  hal::PenSample s;
  s.t_us = t_ms * 1000;
  s.x = x;
  s.y = y;
  s.pressure = tip ? 500 : 0;
  s.tilt_x = 20;
  s.tilt_y = -10;
  s.tool = tool;
  s.buttons = buttons;
  s.in_proximity = true;
  s.tip_down = tip;
  return s;
}

hal::Recording touch(int32_t units_per_mm, int64_t duration_ms, int32_t move_units) {
  hal::Recording r;
  r.info = tablet(units_per_mm);
  r.samples.push_back(at(0, 5000, 5000, false));
  for (int64_t t = 5; t <= duration_ms + 5; t += 5) {
    const int32_t dx = int32_t(move_units * (t - 5) / (duration_ms > 0 ? duration_ms : 1));
    r.samples.push_back(at(t, 5000 + dx, 5000, true));
  }
  r.samples.push_back(at(duration_ms + 10, 5000 + move_units, 5000, false));
  hal::PenSample out = r.samples.back();
  out.in_proximity = false;
  out.tool = hal::PenTool::none;
  out.t_us += 5000;
  r.samples.push_back(out);
  return r;
}

void taps_and_long_presses_in_millimetres(void**) {
  const GestureFilters unfiltered = GestureFilters::none();
  // 100 ms and 1 mm (100 units at 100/mm): a tap, at the touch's first point and time.
  auto ev = events_of(touch(100, 100, 100), unfiltered);
  assert_int_equal(count(ev, GestureType::stroke_begin), 1);
  assert_int_equal(count(ev, GestureType::tap), 1);
  size_t tap = 0, end = 0, begin = 0;
  for (size_t i = 0; i < ev.size(); ++i) {
    if (ev[i].type == GestureType::tap) tap = i;
    if (ev[i].type == GestureType::stroke_end) end = i;
    if (ev[i].type == GestureType::stroke_begin) begin = i;
  }
  assert_int_equal(tap, end + 1);
  assert_true(ev[tap].at.x == ev[begin].at.x && ev[tap].at.t_us == ev[begin].at.t_us);
  // The same 100 units on a tablet of 50 units/mm are 2 mm: a stroke.
  assert_int_equal(count(events_of(touch(50, 100, 100), unfiltered), GestureType::tap), 0);
  // Too long to be a tap.
  assert_int_equal(count(events_of(touch(100, 400, 50), unfiltered), GestureType::tap), 0);
  // Held still for a second: one long press, when 700 ms have passed, at the touch's point.
  ev = events_of(touch(100, 1000, 20), unfiltered);
  assert_int_equal(count(ev, GestureType::long_press), 1);
  assert_int_equal(count(ev, GestureType::tap), 0);
  for (const GestureEvent& e : ev)
    if (e.type == GestureType::long_press) assert_true(e.at.t_us == 5000);
  // Moving away before that: none.
  assert_int_equal(count(events_of(touch(100, 1000, 400), unfiltered), GestureType::long_press), 0);
  // Events carry the tilt in degrees (2 units per degree here) and pressure in [0, 1].
  for (const GestureEvent& e : ev)
    if (e.type == GestureType::stroke_begin) {
      assert_true(e.at.tilt_x == fx::from_int(10) && e.at.tilt_y == fx::from_int(-5));
      assert_true(e.at.pressure == fx::ratio(1, 2));
    }
}

void buttons_tools_and_proximity_by_hand(void**) {
  hal::Recording r;
  r.info = tablet(100);
  r.samples = {at(0, 100, 100, false),
               at(5, 110, 100, false, hal::button_stylus),
               at(10, 120, 100, true, hal::button_stylus | hal::button_stylus2),
               at(15, 130, 100, true, hal::button_stylus2),
               at(20, 140, 100, true, hal::button_stylus2, hal::PenTool::eraser),
               at(25, 150, 100, false, hal::button_stylus2, hal::PenTool::eraser)};
  const std::vector<GestureEvent> ev = events_of(r, GestureFilters::none());
  std::string kinds;
  for (const GestureEvent& e : ev) kinds += char('a' + int(e.type));
  // Letters from 'a' in GestureType's order: proximity_in hover | button_down(0) hover |
  // button_down(1) stroke_begin | button_up(0) stroke_point | stroke_end tap (10 ms, 0.1 mm)
  // tool_change stroke_begin | stroke_end tap hover | at finish(): button_up(1) proximity_out.
  assert_string_equal(kinds.c_str(), "abhbhcidefjcefbik");
  assert_true(ev[2].button == (ButtonId{ButtonGroup::stylus, 0}));
  assert_true(ev[4].button == (ButtonId{ButtonGroup::stylus, 1}));
  assert_true(ev[6].button == (ButtonId{ButtonGroup::stylus, 0}));
  assert_true(ev[8].tool == hal::PenTool::pen);
  assert_true(ev[10].tool == hal::PenTool::eraser && ev[11].tool == hal::PenTool::eraser);
  assert_int_equal(ev.back().at.t_us, 25000);
}

// ------------------------------------------------------------------- the real recordings

// BTN_TOOL_RUBBER presses in an evemu file, read here from its lines.
int rubber_presses(const std::string& text) {
  int n = 0;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream w(line);
    std::string tag, time, type, code, value;
    w >> tag >> time >> type >> code >> value;
    if (tag == "E:" && type == "0001" && code == "0141" && std::strtol(value.c_str(), nullptr, 10) != 0) ++n;
  }
  return n;
}

void real_recordings_classify(void**) {
  struct Case {
    const char* file;
    bool taps;  // every touch in it is a tap (else: every touch is a stroke)
  } cases[] = {{"Wacom_Intuos4_6x9.stylus-tap.events", true},
               {"Wacom_Intuos4_6x9.stylus-drag.events", false},
               {"Wacom_Intuos4_6x9.stylus-move.events", false},
               {"Wacom_Cintiq_12WX.events", false},
               {"UC-LOGIC_Tablet_WP5540U_Pen.events", false}};
  for (const Case& c : cases) {
    const std::string path = data_dir + "/evemu/" + c.file;
    const std::string text = furrow_test::read_file(path);
    const std::string desc = std::strstr(c.file, "Intuos4") ? furrow_test::read_file(data_dir + "/evemu/Wacom_Intuos4_6x9_Pen.desc") : "";
    const furrow_test::EvemuFacts facts = furrow_test::evemu_facts(text, desc);
    const std::vector<GestureEvent> ev = events_of(load(path));
    const int strokes = count(ev, GestureType::stroke_begin), taps = count(ev, GestureType::tap);
    if (strokes != facts.touch_down || taps != (c.taps ? facts.touch_down : 0))
      fail_msg("%s: %d strokes, %d taps; the file has %d touches", c.file, strokes, taps, facts.touch_down);
    assert_int_equal(count(ev, GestureType::stroke_end), strokes);
    assert_int_equal(count(ev, GestureType::proximity_in), count(ev, GestureType::proximity_out));
    assert_true(count(ev, GestureType::hover) > 0);
    int eraser_strokes = 0, eraser_arrivals = 0;
    for (const GestureEvent& e : ev) {
      eraser_strokes += e.type == GestureType::stroke_begin && e.tool == hal::PenTool::eraser;
      eraser_arrivals += (e.type == GestureType::proximity_in || e.type == GestureType::tool_change) && e.tool == hal::PenTool::eraser;
      if (e.type == GestureType::hover) assert_true(e.at.pressure.raw >= 0);
    }
    assert_int_equal(eraser_arrivals, rubber_presses(text));
    if (std::strstr(c.file, "Cintiq")) assert_int_equal(eraser_strokes, 1);
  }
  // The Intuos4 tap recording has one touch; it must be a tap.
  assert_int_equal(count(events_of(load(data_dir + "/evemu/Wacom_Intuos4_6x9.stylus-tap.events")), GestureType::tap), 1);
}

// A UC-Logic H850S recording of its barrel buttons (digimend/UC-Logic_H850S/pen_buttons.hidrec),
// read here as the UC-Logic pen protocol lays out report 9: byte 1 holds in range (0x80), tip
// (0x01) and the buttons (0x02, 0x04), then x, y and pressure as 16-bit little-endian values.
// (hid-recorder files are imported through the descriptor they carry, and this tablet's
// original descriptor does not describe the reports it sends.)
struct ButtonRecording {
  hal::Recording recording;
  int presses = 0;  // 0 -> 1 of a button bit, counted on the report bytes
};

ButtonRecording uclogic_buttons(const std::string& path) {
  ButtonRecording out;
  hal::PenDeviceInfo& info = out.recording.info;
  info.name = "UC-Logic H850S";
  info.x = {0, 32000, 157};
  info.y = {0, 20000, 157};
  info.pressure = {0, 2047, 0};
  std::istringstream in(furrow_test::read_file(path));
  std::string line;
  unsigned held = 0;
  while (std::getline(in, line)) {
    std::istringstream w(line);
    std::string tag;
    double seconds = 0;
    int length = 0;
    w >> tag >> seconds >> length;
    std::vector<unsigned> b;
    std::string hex;
    while (w >> hex) b.push_back(unsigned(std::strtoul(hex.c_str(), nullptr, 16)));
    if (tag != "E:" || b.size() != 8 || b[0] != 0x09) continue;
    hal::PenSample s;
    s.t_us = int64_t(std::llround(seconds * 1e6));
    s.in_proximity = (b[1] & 0x80) != 0;
    s.tip_down = s.in_proximity && (b[1] & 0x01) != 0;
    s.buttons = s.in_proximity ? ((b[1] >> 1) & 3u) : 0;
    s.tool = s.in_proximity ? hal::PenTool::pen : hal::PenTool::none;
    s.x = int32_t(b[2] | b[3] << 8);
    s.y = int32_t(b[4] | b[5] << 8);
    s.pressure = int32_t(b[6] | b[7] << 8);
    out.presses += __builtin_popcount(s.buttons & ~held);
    held = s.buttons;
    out.recording.samples.push_back(s);
  }
  return out;
}

void real_barrel_buttons(void**) {
  const ButtonRecording r = uclogic_buttons(data_dir + "/digimend/UC-Logic_H850S/pen_buttons.hidrec");
  assert_true(r.recording.samples.size() > 900);
  assert_int_equal(r.presses, 4);  // the upper button once, the lower three times
  const std::vector<GestureEvent> ev = events_of(r.recording);
  assert_int_equal(count(ev, GestureType::button_down), r.presses);
  assert_int_equal(count(ev, GestureType::button_up), r.presses);
  int lower = 0, upper = 0;
  for (const GestureEvent& g : ev) {
    if (g.type != GestureType::button_down) continue;
    assert_true(g.button.group == ButtonGroup::stylus);
    assert_true((g.buttons >> g.button.index) & 1u);
    lower += g.button.index == 0;
    upper += g.button.index == 1;
  }
  assert_int_equal(lower, 1);
  assert_int_equal(upper, 3);
  assert_int_equal(count(ev, GestureType::stroke_begin), 0);
}

// The smoothing's goal, on every recording with enough slow and fast samples to tell, with the
// filter its tablet asks for: jitter down 3x, lag under a sample period; and a plain exponential
// filter that takes the jitter down as much lags far more.
void smoothing_meets_its_goal(void**) {
  hal::tablets::Database db;
  std::string e;
  assert_true(db.load_directory(std::string(FURROW_SOURCE_DIR) + "/data/tablets", e));
  struct Case {
    const char* file;
    uint16_t vendor, product;
  } cases[] = {{"/evemu/Wacom_Intuos4_6x9.stylus-drag.events", 0x056a, 0x00b9},
               {"/evemu/UC-LOGIC_Tablet_WP5540U_Pen.events", 0x5543, 0x0004},
               {"/digimend/10moons_10x6/pen_coords.hidrec", 0, 0}};
  int judged = 0, compared = 0;
  for (const Case& c : cases) {
    const hal::Recording r = load(data_dir + c.file);
    hal::PenFilters chosen;
    if (const hal::tablets::Tablet* t = db.find(c.vendor, c.product)) chosen = t->quirks.filters;
    GestureFilters f = GestureFilters::resolve(chosen);
    f.pressure = OneEuroParams{};
    const pen_metrics::Trace raw = pen_metrics::trace(r, GestureFilters::none());
    const pen_metrics::Figures one = pen_metrics::compare(raw, pen_metrics::trace(r, f));
    print_message("%s: jitter %.4f -> %.4f mm (%.1fx), lag %.2f ms, period %.1f ms\n", c.file, one.jitter_raw, one.jitter,
                  one.reduction(), one.lag_ms, one.period_ms);
    assert_true(one.slow_samples >= 20);
    if (one.drawing_samples >= 20) {
      assert_true(one.lag_ms <= one.period_ms);
      ++judged;
    }
    assert_true(one.reduction() >= 3);
    GestureFilters exponential = GestureFilters::none();
    exponential.position = pen_metrics::same_reduction_exponential(r, raw, one.reduction());
    const pen_metrics::Figures ex = pen_metrics::compare(raw, pen_metrics::trace(r, exponential));
    print_message("  exponential at %.2f Hz: %.1fx, lag %.2f ms\n", double(exponential.position.min_cutoff), ex.reduction(),
                  ex.lag_ms);
    // Where the pen only rests after moving fast, no fixed cutoff calms it as much (it is
    // still catching up); elsewhere the one that does lags several times more.
    if (std::fabs(ex.reduction() - one.reduction()) > 0.1 * one.reduction() || one.drawing_samples < 20) continue;
    assert_true(ex.lag_ms > 3 * one.lag_ms);
    ++compared;
  }
  assert_true(judged >= 2);
  assert_true(compared >= 1);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(smoothing_factor_matches_the_formula),
      cmocka_unit_test(parameters_are_exact),
      cmocka_unit_test(filter_behaves),
      cmocka_unit_test(replays_are_bit_identical),
      cmocka_unit_test(taps_and_long_presses_in_millimetres),
      cmocka_unit_test(buttons_tools_and_proximity_by_hand),
      cmocka_unit_test(real_recordings_classify),
      cmocka_unit_test(real_barrel_buttons),
      cmocka_unit_test(smoothing_meets_its_goal),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
