// The kiosk killed with SIGKILL at 50 random moments while it draws a recording of many strokes
// (the demo drawn 20 times over, 220 strokes), restarted each time: the picture it comes back
// with is the recording's up to the last stroke it had said was written (or one more, written
// in the instant before the kill): 0 committed strokes lost.
// And the kiosk comes up, with one line saying what was wrong, on a journal that is cut short,
// has a flipped bit, is empty or is another version's.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/demo_strokes.hpp"
#include "tests/support/files.hpp"
#include "tests/support/splitmix64.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

#include "tests/support/cli.hpp"

namespace {

using furrow_test::contains;
using furrow_test::demo_drawn;
using furrow_test::RunResult;

constexpr int kills = 50;
constexpr int repetitions = 20;

const std::string& long_recording() {
  static const std::string path = [] {
    const std::string p = furrow_test::group_dir() + "/long.fpen";
    furrow_test::write_repeated_demo(p, repetitions);
    return p;
  }();
  return path;
}

const furrow_test::DemoDrawn& long_drawn() {
  static const furrow_test::DemoDrawn drawn = furrow_test::drawn_from(long_recording());
  return drawn;
}

std::string journal_path() { return furrow_test::group_dir() + "/journal"; }
std::string snapshot_path() { return furrow_test::group_dir() + "/snapshot.png"; }

std::vector<std::string> kiosk_args(std::vector<std::string> input) {
  std::vector<std::string> a{furrow_test::furrow_binary, "kiosk"};
  a.insert(a.end(), furrow_test::demo_scene_options.begin(), furrow_test::demo_scene_options.end());
  a.insert(a.end(), {"--journal", journal_path(), "--exit-when-done", "--snapshot", snapshot_path()});
  a.insert(a.end(), input.begin(), input.end());
  return a;
}

// A recording with no samples: the kiosk restarted on it only restores its journal.
const std::string& empty_recording() {
  static const std::string path = [] {
    const std::string p = furrow_test::group_dir() + "/empty.fpen";
    const std::string demo = furrow_test::read_file(std::string(FURROW_SOURCE_DIR) + "/data/demo.fpen");
    const size_t samples = demo.find("\nsamples\n");
    if (samples == std::string::npos) fail_msg("no samples line in data/demo.fpen");
    FILE* f = std::fopen(p.c_str(), "wb");
    std::fputs(demo.substr(0, samples + 9).c_str(), f);
    std::fclose(f);
    return p;
  }();
  return path;
}

// The kiosk restarted on its journal: the hash of the picture it shows.
std::string restarted_hash(RunResult* out = nullptr) {
  const RunResult r = furrow_test::run_program(kiosk_args({"--replay", empty_recording()}), furrow_test::headless, 60);
  if (r.status != 0) fail_msg("restart: status %d: %s", r.status, r.err.c_str());
  if (out) *out = r;
  return furrow_test::hash_line(r.out);
}

// The picture after the first `strokes` strokes of a reference.
std::string after(const furrow_test::DemoDrawn& drawn, size_t strokes) {
  return strokes < drawn.hashes.size() ? furrow::host::hash_hex(drawn.hashes[strokes]) : "(more strokes than drawn)";
}

// The last "journal: N" the kiosk printed: N actions were written.
size_t last_committed(const std::string& out) {
  size_t n = 0, at = 0;
  while ((at = out.find("journal: ", at)) != std::string::npos) {
    n = std::stoul(out.substr(at + 9));
    at += 9;
  }
  return n;
}

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// Waits (polling its output) until the kiosk has written `strokes` strokes; false after 30 s.
bool wait_for_committed(const furrow_test::StartedProgram& p, size_t strokes) {
  const Clock::time_point start = Clock::now();
  while (last_committed(furrow_test::output_so_far(p)) < strokes) {
    if (ms_since(start) > 30'000) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  return true;
}

furrow_test::StartedProgram start_drawing() {
  std::remove(journal_path().c_str());
  furrow_test::StartedProgram p =
      furrow_test::start_program(kiosk_args({"--replay", long_recording(), "--log-journal"}), furrow_test::headless);
  if (p.pid < 0) fail_msg("%s", p.start_error.c_str());
  return p;
}

void killed_fifty_times_it_loses_no_committed_stroke(void**) {
  const furrow_test::DemoDrawn& drawn = long_drawn();
  const size_t total = drawn.strokes.size();
  assert_int_equal(total, repetitions * demo_drawn().strokes.size());
  // One whole run: how long drawing the demo takes (from its first stroke written to its last),
  // and that all of it is journaled and restored.
  furrow_test::StartedProgram whole = start_drawing();
  assert_true(wait_for_committed(whole, 1));
  const Clock::time_point first = Clock::now();
  assert_true(wait_for_committed(whole, total));
  const double drawing_ms = ms_since(first);
  const RunResult done = furrow_test::finish_program(whole, 0, 60);
  if (done.status != 0) fail_msg("whole run: %s", done.err.c_str());
  assert_string_equal(restarted_hash().c_str(), after(drawn, total).c_str());

  // Each kill falls at a random moment from the first stroke written to a little after the
  // last (the startup before it, where nothing is drawn yet, needs no 50 tries): after a random
  // number of strokes written, then up to two strokes' time more, so the moments spread over the
  // drawing however fast the machine is at the time.
  furrow_test::SplitMix64 random{14};
  const double stroke_ms = drawing_ms / double(total);
  int mid_drawing = 0;
  for (int i = 0; i < kills; ++i) {
    furrow_test::StartedProgram p = start_drawing();
    const size_t before_kill = 1 + size_t(random.uniform(0, double(total)));
    if (!wait_for_committed(p, std::min(before_kill, total))) fail_msg("kill %d: the kiosk wrote too few strokes", i);
    std::this_thread::sleep_for(std::chrono::microseconds(int64_t(random.uniform(0, stroke_ms * 2000.0))));
    const RunResult killed = furrow_test::finish_program(p, SIGKILL, 30);
    const size_t committed = last_committed(killed.out);
    const std::string restored = restarted_hash();
    if (restored != after(drawn, committed) && restored != after(drawn, committed + 1))
      fail_msg("kill %d: the kiosk had written %zu strokes; the restart shows %s, not %s (or %s)", i, committed,
               restored.c_str(), after(drawn, committed).c_str(), after(drawn, committed + 1).c_str());
    if (committed < total) ++mid_drawing;
  }
  // The kills fell while strokes were being drawn, not only after.
  std::printf("kills while drawing: %d of %d (drawing took %.0f ms)\n", mid_drawing, kills, drawing_ms);
  if (mid_drawing < kills / 2) fail_msg("only %d of %d kills fell while the demo was drawn", mid_drawing, kills);
}

// A journal of the demo's first `strokes` strokes, as a whole run killed after them leaves it.
std::string journal_of(size_t strokes) {
  std::string t = furrow::host::journal_header() + furrow::host::encode_scene(furrow_test::scene_of(*furrow_test::fresh_session()));
  for (size_t i = 0; i < strokes; ++i) t += furrow::host::encode_stroke(demo_drawn().strokes[i]);
  return t;
}

void write_journal(const std::string& bytes) {
  std::remove(journal_path().c_str());
  FILE* f = std::fopen(journal_path().c_str(), "wb");
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
}

// The restart's stderr has exactly one line about the damage, naming the journal.
void expect_one_damage_line(const RunResult& r, const std::string& words) {
  size_t lines = 0, at = 0;
  while ((at = r.err.find("furrow: journal: ", at)) != std::string::npos) {
    const size_t end = r.err.find('\n', at);
    const std::string line = r.err.substr(at, end - at);
    if (!contains(line, " restored")) {
      ++lines;
      if (!contains(line, journal_path()) || !contains(line, words)) fail_msg("unexpected: %s", line.c_str());
    }
    at = end;
  }
  if (lines != 1) fail_msg("%zu damage lines, expected 1: %s", lines, r.err.c_str());
}

void damaged_journals_are_said_once_and_the_kiosk_comes_up(void**) {
  RunResult r;
  const furrow_test::DemoDrawn& demo = demo_drawn();
  const std::string three = journal_of(3), five = journal_of(5);
  write_journal(five.substr(0, three.size() + 10));  // cut in the fourth stroke
  assert_string_equal(restarted_hash(&r).c_str(), after(demo, 3).c_str());
  expect_one_damage_line(r, "cut short at byte");
  std::string flipped = five;
  flipped[three.size() + 30] = char(flipped[three.size() + 30] ^ 4);
  write_journal(flipped);
  assert_string_equal(restarted_hash(&r).c_str(), after(demo, 3).c_str());
  expect_one_damage_line(r, "CRC");
  write_journal("");
  assert_string_equal(restarted_hash(&r).c_str(), after(demo, 0).c_str());
  expect_one_damage_line(r, "empty");
  std::string other = five;
  other[8] = 9;
  write_journal(other);
  assert_string_equal(restarted_hash(&r).c_str(), after(demo, 0).c_str());
  expect_one_damage_line(r, "version 9, not " + std::to_string(furrow::host::journal_version) + ": set aside as " + journal_path() + ".old-");
  // A damaged journal once cut is whole again: the next restart says nothing of it.
  write_journal(five.substr(0, three.size() + 10));
  restarted_hash();
  assert_string_equal(restarted_hash(&r).c_str(), after(demo, 3).c_str());
  assert_false(contains(r.err, "cut"));
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(killed_fifty_times_it_loses_no_committed_stroke),
      cmocka_unit_test(damaged_journals_are_said_once_and_the_kiosk_comes_up),
  };
  return cmocka_run_group_tests(tests, furrow_test::make_group_dir, furrow_test::remove_group_dir);
}
