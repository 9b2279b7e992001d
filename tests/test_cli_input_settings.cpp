// The pen settings as a user gives them: `furrow kiosk` and `furrow record` options, the kiosk's
// configuration file (--config, $XDG_CONFIG_HOME/furrow/furrow.conf), the command line over the
// file, and one-line errors with non-zero exits. Runs the built program headless on the real
// recordings.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/run.hpp"

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

static const std::string furrow = std::string(FURROW_BINARY_DIR) + "/bin/furrow";
static const std::string evemu_dir = std::string(FURROW_SHARED_DATA) + "/evemu";
static const std::string tap = evemu_dir + "/Wacom_Intuos4_6x9.stylus-tap.events";
// The group's own temporary folder (made in setup, removed at the end).
static const std::string& scratch = furrow_test::group_dir();

using Run = furrow_test::RunResult;

// Headless, and with a configuration folder of the test's own (so no file of the machine's counts).
static Run run(const std::string& args, const std::string& xdg = scratch + "/no-config") {
  return furrow_test::run_program(furrow_test::split_words(furrow + " " + args),
                                  {{"SDL_VIDEODRIVER", "dummy"}, {"XDG_CONFIG_HOME", xdg}});
}

static void write(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  furrow_test::write_text(path, text);
}

static void one_line_error(const Run& r, const char* says) {
  if (r.status == 0 || r.err.find(says) == std::string::npos || r.err.find('\n') != r.err.size() - 1)
    fail_msg("status %d, stderr '%s' (expected one line with '%s')", r.status, r.err.c_str(), says);
}

// The kiosk's drawing, as the hash it prints of its last frame.
static std::string kiosk_hash(const std::string& args, const std::string& xdg = scratch + "/no-config") {
  const Run r = run("kiosk --model builtin:sphere --size 320x200 --threads 1 --exit-when-done --snapshot " + scratch +
                        "/kiosk.png " + args,
                    xdg);
  if (r.status != 0) fail_msg("kiosk %s: %s", args.c_str(), r.err.c_str());
  const size_t at = r.out.find("hash: ");
  assert_true(at != std::string::npos);
  return r.out.substr(at + 6, 16);
}

static void bad_values(void** state) {
  (void)state;
  one_line_error(run("kiosk --rotate 45"), "--rotate: expected 0, 90, 180 or 270");
  one_line_error(run("kiosk --pressure-curve gamma:99"), "--pressure-curve: gamma must be a number in 0.1..10");
  one_line_error(run("kiosk --tip-threshold 1,5"), "--tip-threshold: expected ON[,OFF]");
  one_line_error(run("kiosk --area 0,0,2,1"), "--area: expected LEFT,TOP,RIGHT,BOTTOM");
  one_line_error(run("kiosk --stuck-tip-timeout-ms soon"), "--stuck-tip-timeout-ms: expected whole milliseconds");
  one_line_error(run("kiosk --pad-actions button:1=erase"), "--pad-actions: 'button:1=erase': unknown action (clear, undo, redo or none)");
  one_line_error(run("record --input " + tap + " -o " + scratch + "/x.fpen --rotate 91"), "--rotate: expected");
  assert_false(std::filesystem::exists(scratch + "/x.fpen"));
  // A bad configuration file: its name, the line and the problem; nothing opens.
  write(scratch + "/bad.conf", "# kiosk\n[pen]\nrotate = 90\nleft-handed = maybe\n");
  one_line_error(run("kiosk --config " + scratch + "/bad.conf"), (scratch + "/bad.conf:4: left-handed: expected true or false").c_str());
  write(scratch + "/garbage.conf", "[pen]\nrotate 90\n");
  one_line_error(run("kiosk --config " + scratch + "/garbage.conf"), (scratch + "/garbage.conf:2: expected [section]").c_str());
  one_line_error(run("kiosk --config " + scratch + "/missing.conf"), (scratch + "/missing.conf: cannot open: No such file").c_str());
  // The frame controls' bindings from the file: a wrong one named with the file and line; the
  // command line's take its place.
  write(scratch + "/pad.conf", "[pen]\nrotate = 0\n[kiosk]\npad-actions = button:1=undo, dial:1+=erase\n");
  one_line_error(run("kiosk --config " + scratch + "/pad.conf"),
                 (scratch + "/pad.conf:4: pad-actions: 'dial:1+=erase': unknown action").c_str());
  const Run overridden = run("kiosk --config " + scratch + "/pad.conf --pad-actions button:1=clear --model builtin:sphere "
                             "--size 160x100 --threads 1 --exit-when-done --snapshot " + scratch + "/pad.png");
  if (overridden.status != 0) fail_msg("--pad-actions over the file's: %s", overridden.err.c_str());
  write(scratch + "/pad-empty.conf", "[kiosk]\npad-actions =\n");
  one_line_error(run("kiosk --config " + scratch + "/pad-empty.conf"), (scratch + "/pad-empty.conf:2: pad-actions: expected").c_str());
  // The one found in $XDG_CONFIG_HOME is read the same way.
  write(scratch + "/xdg-bad/furrow/furrow.conf", "[pen]\ncolour = red\n");
  one_line_error(run("kiosk", scratch + "/xdg-bad"), "/xdg-bad/furrow/furrow.conf:2: colour: unknown key");
}

// A recording made through `furrow record` with --rotate 90 is the plain one turned: x from the
// tablet's y (mirrored), y from its x, the ranges swapped; --pressure-curve changes pressures only.
static void record_with_settings(void** state) {
  (void)state;
  const std::string plain = scratch + "/plain.fpen", turned = scratch + "/turned.fpen", curved = scratch + "/curved.fpen";
  assert_int_equal(run("record --input " + tap + " -o " + plain).status, 0);
  assert_int_equal(run("record --input " + tap + " --rotate 90 -o " + turned).status, 0);
  assert_int_equal(run("record --input " + tap + " --pressure-curve gamma:3 -o " + curved).status, 0);
  auto lines = [](const std::string& path) {
    std::vector<std::vector<long long>> rows;
    std::vector<std::string> header;
    std::istringstream in(furrow_test::read_file(path));
    std::string line;
    bool samples = false;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      if (!samples) {
        header.push_back(line);
        samples = line == "samples";
        continue;
      }
      std::istringstream w(line);
      std::vector<long long> v(6);
      for (long long& x : v) w >> x;
      rows.push_back(v);
    }
    return std::make_pair(header, rows);
  };
  const auto [ph, p] = lines(plain);
  const auto [th, t] = lines(turned);
  const auto [ch, c] = lines(curved);
  assert_true(p.size() > 50);
  assert_int_equal(t.size(), p.size());
  assert_int_equal(c.size(), p.size());
  assert_string_equal(ph[2].c_str(), "x 0 44704 200");
  assert_string_equal(th[2].c_str(), "x 0 27940 200");
  assert_string_equal(th[3].c_str(), "y 0 44704 200");
  int pressed = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    assert_int_equal(t[i][1], 27940 - p[i][2]);
    assert_int_equal(t[i][2], p[i][1]);
    assert_int_equal(t[i][3], p[i][3]);
    assert_int_equal(c[i][1], p[i][1]);
    assert_true(c[i][3] <= p[i][3]);  // p^3 presses less
    if (p[i][3] > 100) {
      ++pressed;
      const double n = double(p[i][3]) / 2047;
      assert_true(std::llabs(c[i][3] - (long long)(n * n * n * 2047 + 0.5)) <= 1);
    }
  }
  assert_true(pressed > 10);
}

// The kiosk draws a recording given as its pen turned by the settings, from the file or the
// command line alike, and the command line wins over the file.
static void kiosk_config_file(void** state) {
  (void)state;
  const std::string plain = kiosk_hash("--input " + tap);
  const std::string turned = kiosk_hash("--input " + tap + " --rotate 180");
  assert_string_not_equal(plain.c_str(), turned.c_str());
  assert_string_equal(kiosk_hash("--input " + tap).c_str(), plain.c_str());  // the same drawing again

  write(scratch + "/turned.conf", "[pen]\ninput = " + tap + "\nrotate = 180   ; upside down\n");
  assert_string_equal(kiosk_hash("--config " + scratch + "/turned.conf").c_str(), turned.c_str());
  assert_string_equal(kiosk_hash("--config " + scratch + "/turned.conf --rotate 0").c_str(), plain.c_str());
  // Found in $XDG_CONFIG_HOME without --config.
  write(scratch + "/xdg/furrow/furrow.conf", "[pen]\ninput = " + tap + "\nleft-handed = true\n");
  const std::string left = kiosk_hash("", scratch + "/xdg");
  assert_string_equal(left.c_str(), turned.c_str());  // left-handed is the half turn
  assert_string_equal(kiosk_hash("--right-handed", scratch + "/xdg").c_str(), plain.c_str());
  // --demo and --replay draw the recording as it was recorded.
  const std::string demo = std::string(FURROW_SOURCE_DIR) + "/data/demo.fpen";
  assert_string_equal(kiosk_hash("--replay " + demo + " --rotate 180").c_str(), kiosk_hash("--replay " + demo).c_str());
}

static int setup(void** state) {
  furrow_test::make_group_dir(state);
  std::filesystem::create_directories(scratch + "/no-config");
  return 0;
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(bad_values),
      cmocka_unit_test(record_with_settings),
      cmocka_unit_test(kiosk_config_file),
  };
  return cmocka_run_group_tests(tests, setup, furrow_test::remove_group_dir);
}
