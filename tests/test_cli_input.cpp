// furrow decode / import / devices as a user runs them: output format, exit codes, one-line
// errors, atomic output files. Runs the built program on the real recordings.
#include <sys/wait.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/evemu.hpp"
#include "tests/support/hal_input.hpp"
#include "tests/support/run.hpp"

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

static const std::string furrow_binary = std::string(FURROW_BINARY_DIR) + "/bin/furrow";
static const std::string evemu_dir = std::string(FURROW_SHARED_DATA) + "/evemu";
static const std::string hid_dir = std::string(FURROW_SHARED_DATA) + "/hid";
// The group's own temporary folder (made in setup, removed at the end).
static const std::string& scratch = furrow_test::group_dir();

using Run = furrow_test::RunResult;

static Run run(const std::string& args) { return furrow_test::run_program(furrow_test::split_words(furrow_binary + " " + args)); }

static std::vector<std::vector<std::string>> sample_lines(const std::string& out) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream w(line);
    std::vector<std::string> f;
    std::string x;
    while (w >> x) f.push_back(x);
    rows.push_back(f);
  }
  return rows;
}

static void decode_evemu(void** state) {
  (void)state;
  for (const std::string& path : furrow_test::files_with_suffix(evemu_dir, ".events")) {
    const Run r = run("decode " + path);
    assert_int_equal(r.status, 0);
    const std::string desc = path.find("Intuos4") != std::string::npos
                                 ? furrow_test::read_file(evemu_dir + "/Wacom_Intuos4_6x9_Pen.desc") : std::string{};
    const auto facts = furrow_test::evemu_facts(furrow_test::read_file(path), desc);
    const auto rows = sample_lines(r.out);
    assert_int_equal(rows.size(), facts.frames_with_pen_state);
    int downs = 0;
    bool tip = false;
    long long last_t = -1;
    for (const auto& f : rows) {
      assert_int_equal(f.size(), 7);  // t_us x y pressure tilt_x tilt_y flags
      const long long t = std::atoll(f[0].c_str());
      assert_true(t >= last_t);
      last_t = t;
      const bool down = f[6].find('T') != std::string::npos;
      if (down && !tip) ++downs;
      tip = down;
      const long long x = std::atoll(f[1].c_str());
      assert_true(x >= facts.absinfo.at(0).first && x <= facts.absinfo.at(0).second);
    }
    assert_int_equal(downs, facts.touch_down);
    assert_non_null(strstr(r.out.c_str(), "# t_us x y pressure tilt_x tilt_y flags"));
  }
}

static std::string hex_line(const std::vector<uint8_t>& b) {
  std::string s;
  char h[4];
  for (uint8_t v : b) std::snprintf(h, sizeof h, " %02x", v), s += h;
  return s;
}

static void decode_hid_recorder(void** state) {
  (void)state;
  // A stylus descriptor with no reports: zero samples, exit 0. (The H1161's descriptor as the
  // kernel rewrote it, under a product no tablets file names: read as it declares. Under its
  // own ids the recording would be taken as the raw tablet's, in UC-Logic's v2 layout.)
  const auto pen = furrow_test::read_bytes(hid_dir + "/Huion_H1161__0003:256C:006D.0008.hid.bin");
  const std::string empty = scratch + "/pen-no-reports.hid";
  {
    std::ofstream f(empty);
    f << "# recorded with nothing drawn\nD: 0\nR: " << pen.size() << hex_line(pen) << "\nN: a pen\nI: 3 1234 5678\n";
  }
  Run r = run("decode " + empty);
  assert_int_equal(r.status, 0);
  assert_int_equal(sample_lines(r.out).size(), 0);
  assert_non_null(strstr(r.out.c_str(), "# format: hid-recorder"));
  // Two pen reports and a pad report: two samples, decoded.
  {
    std::ofstream f(empty, std::ios::app);
    std::vector<uint8_t> rep(12, 0);
    rep[0] = 8;
    rep[1] = 0x41;                                        // tip + in range
    hal_test::pack_bits(rep, 16, 24, 30000);              // X
    hal_test::pack_bits(rep, 40, 24, 20000);              // Y
    hal_test::pack_bits(rep, 64, 16, 4096);               // pressure
    f << "E: 000001.000000 12" << hex_line(rep) << "\n";
    f << "E: 000001.002000 2 f7 00\n";
    rep[1] = 0x40;
    f << "E: 000001.005000 12" << hex_line(rep) << "\n";
  }
  r = run("decode " + empty);
  assert_int_equal(r.status, 0);
  const auto rows = sample_lines(r.out);
  assert_int_equal(rows.size(), 2);
  assert_string_equal(rows[0][0].c_str(), "0");
  assert_string_equal(rows[0][1].c_str(), "30000");
  assert_string_equal(rows[0][2].c_str(), "20000");
  assert_string_equal(rows[0][3].c_str(), "4096");
  assert_string_equal(rows[0][6].c_str(), "PT");
  assert_string_equal(rows[1][0].c_str(), "5000");
  assert_string_equal(rows[1][6].c_str(), "P");
  // A descriptor without any pen field: reported as such, non-zero exit, one line.
  const auto vendor = furrow_test::read_bytes(hid_dir + "/Huion_H580X__0003:256C:0064.0004.hid.bin");
  const std::string nopen = scratch + "/no-pen.txt";
  {
    std::ofstream f(nopen);
    f << "R: " << vendor.size() << hex_line(vendor) << "\nN: vendor interface\n";
  }
  r = run("decode " + nopen);
  assert_int_not_equal(r.status, 0);
  assert_non_null(strstr(r.err.c_str(), "no pen field"));
  assert_non_null(strstr(r.err.c_str(), nopen.c_str()));
  assert_int_equal(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  assert_true(r.out.empty());
}

static void bad_input(void** state) {
  (void)state;
  const std::string garbage = scratch + "/garbage.events";
  {
    std::ofstream f(garbage);
    f << "# EVEMU 1.2\nN: x\nthis line is garbage\n";
  }
  Run r = run("decode " + garbage);
  assert_int_not_equal(r.status, 0);
  assert_non_null(strstr(r.err.c_str(), "garbage.events:3:"));
  assert_int_equal(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  r = run("decode " + scratch + "/missing.events");
  assert_int_not_equal(r.status, 0);
  r = run("decode");
  assert_int_not_equal(r.status, 0);
}

static void import_to_fpen_and_back(void** state) {
  (void)state;
  const std::string in = evemu_dir + "/Wacom_Cintiq_12WX.events";
  const std::string out = scratch + "/cintiq.fpen";
  std::filesystem::remove(out);
  Run r = run("import " + in + " -o " + out);
  assert_int_equal(r.status, 0);
  assert_true(std::filesystem::exists(out));
  // Decoding the .fpen gives the samples decoding the evemu file gave.
  const Run a = run("decode " + in), b = run("decode " + out);
  assert_int_equal(b.status, 0);
  assert_true(sample_lines(a.out) == sample_lines(b.out));
  // And to evemu, which decodes to the same samples again.
  const std::string ev = scratch + "/cintiq.evemu";
  r = run("import " + in + " -o " + ev + " --format evemu");
  assert_int_equal(r.status, 0);
  const Run c = run("decode " + ev);
  assert_true(sample_lines(a.out) == sample_lines(c.out));
  // A failed import leaves no output file behind.
  const std::string none = scratch + "/never.fpen";
  std::filesystem::remove(none);
  r = run("import " + scratch + "/garbage.events -o " + none);
  assert_int_not_equal(r.status, 0);
  assert_false(std::filesystem::exists(none));
}

static void record_from_replay(void** state) {
  (void)state;
  // furrow record reads any pen source; a replay of a real recording stands in for a tablet.
  const std::string out = scratch + "/recorded.fpen";
  std::filesystem::remove(out);
  const std::string src = evemu_dir + "/Wacom_Intuos4_6x9.stylus-tap.events";
  Run r = run("record --input replay:" + src + " -o " + out);
  assert_int_equal(r.status, 0);
  const Run a = run("decode " + src), b = run("decode " + out);
  assert_true(sample_lines(a.out) == sample_lines(b.out));
  r = run("devices");
  assert_int_equal(r.status, 0);
  assert_non_null(strstr(r.out.c_str(), "backends:"));
  r = run("devices --input evdev:/nonexistent/event0");
  assert_int_not_equal(r.status, 0);
  assert_non_null(strstr(r.err.c_str(), "/nonexistent/event0"));
  r = run("record --input hidapi:zz -o " + out);
  assert_int_not_equal(r.status, 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(decode_evemu),
      cmocka_unit_test(decode_hid_recorder),
      cmocka_unit_test(bad_input),
      cmocka_unit_test(import_to_fpen_and_back),
      cmocka_unit_test(record_from_replay),
  };
  return cmocka_run_group_tests(tests, furrow_test::make_group_dir, furrow_test::remove_group_dir);
}
