// The pen's smoothing as data: the 1€ filter settings parsed exactly from text, given per tablet
// in data/tablets (PenFilter=, PressureFilter=) and in the pen settings (pen-filter,
// pressure-filter: the configuration file and the command line), and handed on by the sources
// (PenSource::filters) with the settings over the tablets file.
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "hal/hal.hpp"
#include "hal/input/input.hpp"
#include "hal/process/process.hpp"
#include "hal/replay/replay.hpp"
#include "hal/settings/settings.hpp"
#include "hal/tablets/tablets.hpp"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow::hal;

namespace {

OneEuroSetting parsed(const char* text) {
  OneEuroSetting s;
  std::string e;
  if (!process::parse_one_euro(text, s, e)) fail_msg("'%s' refused: %s", text, e.c_str());
  return s;
}

void settings_are_exact_decimals(void**) {
  const OneEuroSetting a = parsed("1.5,0.02");
  assert_true(a.on);
  assert_int_equal(a.min_cutoff_e6, 1500000);
  assert_int_equal(a.beta_e6, 20000);
  assert_int_equal(a.d_cutoff_e6, 1000000);  // the derivative cutoff's default, 1 Hz
  const OneEuroSetting b = parsed(" .25 , 0 ,12.000001");
  assert_int_equal(b.min_cutoff_e6, 250000);
  assert_int_equal(b.beta_e6, 0);
  assert_int_equal(b.d_cutoff_e6, 12000001);
  const OneEuroSetting top = parsed("1000,1000,1000");
  assert_int_equal(top.min_cutoff_e6, 1000000000);
  const OneEuroSetting off = parsed("off");
  assert_false(off.on);
  assert_true(off == OneEuroSetting{});

  const char* bad[] = {"", "on", "1", "1,", ",1", "0,1", "1,2,3,4", "1,-0.5", "-1,2", "1.0000001,1", "1001,0",
                       "1,1001", "1,1,0", "1e1,1", "1,,2", "1;2", "Off", "1,2 3", "0x10,1", "1234567890,1"};
  for (const char* t : bad) {
    OneEuroSetting s;
    std::string e;
    if (process::parse_one_euro(t, s, e)) fail_msg("'%s' accepted", t);
    if (e.find("filter '") != 0 || e.find("expected off or MIN_CUTOFF,BETA[,D_CUTOFF]") == std::string::npos)
      fail_msg("'%s': %s", t, e.c_str());
  }
}

void settings_file_and_command_line(void**) {
  settings::PenSettings s;
  std::string e;
  assert_true(settings::parse_text("[pen]\npen-filter = 2,0.5,3\npressure-filter = off\n", "f.conf", s, e));
  assert_true(*s.pen_filter == parsed("2,0.5,3"));
  assert_false(s.pressure_filter->on);
  // Filters are not sample processing: a recording is still drawn as recorded.
  assert_false(s.changes_processing());
  const PenFilters f = settings::filters(s);
  assert_true(*f.position == parsed("2,0.5,3"));
  assert_true(*f.pressure == OneEuroSetting{});

  // The command line over the file, key by key.
  settings::PenSettings given;
  assert_true(settings::from_options({{"pen-filter", "off"}, {"pressure-filter", ""}}, given, e));
  s.merge(given);
  assert_false(s.pen_filter->on);
  assert_false(s.pressure_filter->on);

  assert_false(settings::parse_text("[pen]\n\npen-filter = 2\n", "bad.conf", s, e));
  assert_string_equal(e.c_str(),
                      "bad.conf:3: pen-filter: expected off or MIN_CUTOFF,BETA[,D_CUTOFF] (cutoffs in (0, 1000] Hz, "
                      "beta in [0, 1000], up to 6 decimals), not '2'");
  assert_false(settings::from_options({{"pressure-filter", "fast"}}, given, e));
  assert_true(e.rfind("--pressure-filter: expected off or", 0) == 0);

  // Both are options of a command that draws, not of one that only records samples.
  int drawing = 0;
  for (const settings::OptionText& o : settings::options) drawing += o.drawing;
  assert_int_equal(drawing, 2);
  for (const settings::OptionText& o : settings::options)
    assert_true(o.drawing == (o.key == "pen-filter" || o.key == "pressure-filter"));
}

void tablets_files_give_filters(void**) {
  tablets::Database db;
  std::string e;
  assert_true(db.parse("[Some Tablet]\nMatchUSB=1234:5678\nPenFilter=1.25,0.3\nPressureFilter=off\n", "t.tablet", e));
  const tablets::Tablet* t = db.find(0x1234, 0x5678);
  assert_non_null(t);
  assert_true(*t->quirks.filters.position == parsed("1.25,0.3"));
  assert_false(t->quirks.filters.pressure->on);
  assert_false(db.parse("[Other]\nMatchUSB=1:2\n\nPenFilter=fast\n", "u.tablet", e));
  assert_true(e.rfind("u.tablet:4: PenFilter: filter 'fast': expected off", 0) == 0);

  // The shipped files load, and the Intuos4's asks for its measured smoothing.
  tablets::Database shipped;
  assert_true(shipped.load_directory(std::string(FURROW_SOURCE_DIR) + "/data/tablets", e));
  const tablets::Tablet* intuos4 = shipped.find(0x056a, 0x00b9);
  assert_non_null(intuos4);
  assert_true(*intuos4->quirks.filters.position == parsed("1,0.3,4"));
  assert_false(intuos4->quirks.filters.pressure.has_value());
}

void sources_hand_the_filters_on(void**) {
  Recording r;
  r.info.name = "pen";
  r.info.x = {0, 1000, 10};
  r.info.y = {0, 1000, 10};
  for (int i = 0; i < 5; ++i) {
    PenSample s;
    s.t_us = i * 5000;
    s.x = s.y = 100 + i;
    s.in_proximity = true;
    r.samples.push_back(s);
  }
  // A recording asks for nothing.
  std::unique_ptr<PenSource> replay = make_replay_source(r, ReplayPace::fast);
  assert_false(replay->filters().position.has_value());
  assert_false(replay->filters().pressure.has_value());
  // Processing hands on what its options carry (the tablets file's, for a device), and changes
  // no sample for it.
  process::ProcessOptions o;
  o.tip_on = o.tip_off = 0;
  o.filters.position = parsed("3,0.1");
  std::unique_ptr<PenSource> processed = process::make_processed_source(make_replay_source(r, ReplayPace::fast), o);
  assert_true(*processed->filters().position == parsed("3,0.1"));
  assert_false(processed->filters().pressure.has_value());
  std::vector<PenSample> out;
  processed->read(out, 1 << 30);
  assert_int_equal(out.size(), r.samples.size());
  for (size_t i = 0; i < out.size(); ++i) assert_true(out[i] == r.samples[i]);

  // merge: what is given over what was there.
  PenFilters mine;
  mine.position = parsed("1,1");
  mine.pressure = parsed("2,2");
  PenFilters over;
  over.pressure = parsed("off");
  mine.merge(over);
  assert_true(*mine.position == parsed("1,1"));
  assert_false(mine.pressure->on);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(settings_are_exact_decimals),
      cmocka_unit_test(settings_file_and_command_line),
      cmocka_unit_test(tablets_files_give_filters),
      cmocka_unit_test(sources_hand_the_filters_on),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
