// evemu recordings as the tests and benchmarks need them. The E: lines are read by the
// importer's own reader (import::parse_evemu_events, checked on its own in test_import_evemu);
// what the events mean here (frames, BTN_TOUCH transitions, the pen's position) is worked out
// independently of the evdev tablet state machine, and the A: lines are read independently of
// the importer, so a test compares two readings.
#pragma once

#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "hal/evdev/evdev.hpp"
#include "hal/import/import.hpp"
#include "tests/support/files.hpp"

namespace furrow_test {

struct EvemuFacts {
  std::map<int, std::pair<long long, long long>> absinfo;  // code -> (min, max) from A: lines
  int frames_with_pen_state = 0;  // SYN_REPORT frames holding at least one EV_ABS or EV_KEY event
  int touch_down = 0, touch_up = 0;  // BTN_TOUCH 0->1 and 1->0 transitions
};

inline EvemuFacts evemu_facts(const std::string& events_text, const std::string& desc_text) {
  EvemuFacts f;
  auto scan_a = [&](const std::string& t) {
    std::istringstream in(t);
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("A:", 0) != 0) continue;
      std::istringstream w(line.substr(2));
      std::string code;
      long long mn = 0, mx = 0;
      w >> code >> mn >> mx;
      f.absinfo[int(std::strtol(code.c_str(), nullptr, 16))] = {mn, mx};
    }
  };
  scan_a(desc_text);
  scan_a(events_text);
  std::vector<furrow::hal::evdev::InputEvent> events;
  std::string error;
  if (!furrow::hal::import::parse_evemu_events(events_text, events, error)) return f;
  bool pen = false;
  int touch = 0;
  for (const auto& e : events) {
    if (e.type == 0 && e.code == 0) {
      if (pen) ++f.frames_with_pen_state;
      pen = false;
    } else if (e.type == 1 || e.type == 3) {
      pen = true;
    }
    if (e.type == 1 && e.code == 0x14a) {
      const int v = e.value != 0;
      if (v && !touch) ++f.touch_down;
      if (!v && touch) ++f.touch_up;
      touch = v;
    }
  }
  return f;
}

// The pen at each SYN_REPORT of an evemu recording: the position scaled from the tablet's
// 0..max_x, 0..max_y to w x h pixels, the pressure from 0..max_p to 0..1, and whether the tip
// touches (BTN_TOUCH). False with `error` when the file cannot be read or parsed.
struct EvemuPenPoint {
  double x, y, pressure;
  bool touching;
};
inline bool evemu_pen_points(const std::string& path, double max_x, double max_y, double max_p, int w, int h,
                             std::vector<EvemuPenPoint>& out, std::string& error) {
  std::string text;
  if (!read_file(path, text)) return error = path + ": cannot read", false;
  std::vector<furrow::hal::evdev::InputEvent> events;
  if (!furrow::hal::import::parse_evemu_events(text, events, error)) return error = path + ":" + error, false;
  out.clear();
  double x = 0, y = 0, p = 0;
  bool touching = false;
  for (const auto& e : events) {
    if (e.type == 3 && e.code == 0) x = e.value;
    if (e.type == 3 && e.code == 1) y = e.value;
    if (e.type == 3 && e.code == 0x18) p = e.value;
    if (e.type == 1 && e.code == 0x14a) touching = e.value != 0;
    if (e.type == 0 && e.code == 0) out.push_back({x / max_x * w, y / max_y * h, p / max_p, touching});
  }
  return true;
}

}  // namespace furrow_test
