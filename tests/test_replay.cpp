// The .fpen recording: the parser reads good files exactly and rejects each kind of bad input
// with the right line number; format_* round-trips with the parser; the writer survives being
// interrupted; the replay source paces samples; the source spec picks the right backend; and
// furrow-make-demo regenerates the committed demo byte for byte.
#include <dirent.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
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

#include "hal/hal.hpp"
#include "hal/input/input.hpp"
#include "hal/replay/replay.hpp"
#include "tests/support/files.hpp"
#include "tests/support/pen_samples.hpp"
#include "tests/support/run.hpp"

using namespace furrow::hal;
using furrow_test::pen_sample;

namespace {

const std::string demo_path = std::string(FURROW_SOURCE_DIR) + "/data/demo.fpen";

const char* good_header =
    "furrow-pen 1\n"
    "device Test Tablet\n"
    "x 0 1000 100\n"
    "y -500 500 100\n"
    "pressure 0 1023 0\n"
    "tilt_x -60 60 1\n"
    "tilt_y -60 60 1\n"
    "samples\n";

// Runs `child` in a forked process, which ends it with _exit(code) (it must not assert: the
// parent holds the test's state), and returns the code.
template <typename F>
int exit_status_of_child(F&& child) {
  const pid_t pid = fork();
  assert_true(pid >= 0);
  if (pid == 0) {
    child();
    _exit(99);
  }
  int status = 0;
  assert_int_equal(waitpid(pid, &status, 0), pid);
  assert_true(WIFEXITED(status));
  return WEXITSTATUS(status);
}

PenDeviceInfo test_info() {
  PenDeviceInfo info;
  info.name = "Test Tablet";
  info.x = {0, 1000, 100};
  info.y = {-500, 500, 100};
  info.pressure = {0, 1023, 0};
  info.tilt_x = {-60, 60, 1};
  info.tilt_y = {-60, 60, 1};
  return info;
}

// ------------------------------------------------------------------------------------------
// Parsing good input

void parses_a_hand_written_recording(void**) {
  // Comments, blank lines, any header order, tabs and runs of spaces, CRLF on some lines and no
  // newline at the very end.
  const std::string text =
      "# recorded at the east gallery\n"
      "\n"
      "furrow-pen 1\r\n"
      "  # indented comment\n"
      "pressure 0 2047 0\n"
      "device   Wacom Intuos4 6x9 Pen  \r\n"
      "y 0 27940 200\n"
      "x 0 44704 200\n"
      "tilt_y -64 63 1\n"
      "tilt_x -64 63 1\n"
      "samples\n"
      "# t_us x y pressure tilt_x tilt_y tool flags\n"
      "100 4488 4680 0 20 -3 p r\n"
      "\t5100\t4508  4741 311 19 -3 p rd\r\n"
      "\n"
      "5100 4520 4760 900 -64 63 e dr123\n"
      "9000 0 27940 2047 0 0 - -";
  Recording r;
  std::string error;
  assert_true(parse_recording(text, r, error));
  assert_string_equal(r.info.name.c_str(), "Wacom Intuos4 6x9 Pen");
  assert_true((r.info.x == AxisRange{0, 44704, 200}));
  assert_true((r.info.y == AxisRange{0, 27940, 200}));
  assert_true((r.info.pressure == AxisRange{0, 2047, 0}));
  assert_true((r.info.tilt_x == AxisRange{-64, 63, 1}));
  assert_true((r.info.tilt_y == AxisRange{-64, 63, 1}));
  assert_int_equal(r.samples.size(), 4);

  const PenSample& a = r.samples[0];
  assert_int_equal(a.t_us, 100);
  assert_int_equal(a.x, 4488);
  assert_int_equal(a.y, 4680);
  assert_int_equal(a.pressure, 0);
  assert_int_equal(a.tilt_x, 20);
  assert_int_equal(a.tilt_y, -3);
  assert_true(a.tool == PenTool::pen);
  assert_true(a.in_proximity);
  assert_false(a.tip_down);
  assert_int_equal(a.buttons, 0);

  assert_true(r.samples[1].tip_down && r.samples[1].in_proximity);
  assert_int_equal(r.samples[1].pressure, 311);

  const PenSample& c = r.samples[2];
  assert_int_equal(c.t_us, 5100);  // equal timestamps are fine
  assert_true(c.tool == PenTool::eraser);
  assert_true(c.in_proximity && c.tip_down);
  assert_int_equal(c.buttons, button_stylus | button_stylus2 | button_stylus3);
  assert_int_equal(c.tilt_x, -64);
  assert_int_equal(c.tilt_y, 63);

  const PenSample& d = r.samples[3];
  assert_true(d.tool == PenTool::none);
  assert_false(d.in_proximity);
  assert_false(d.tip_down);
  assert_int_equal(d.y, 27940);
}

void accepts_a_header_without_samples_and_a_byte_order_mark(void**) {
  Recording r;
  std::string error;
  assert_true(parse_recording(std::string("\xEF\xBB\xBF") + good_header, r, error));
  assert_int_equal(r.samples.size(), 0);
  // An empty device name is allowed.
  std::string text = good_header;
  text.replace(text.find("device Test Tablet"), 18, "device");
  assert_true(parse_recording(text, r, error));
  assert_string_equal(r.info.name.c_str(), "");
}

// The example in docs/RECORDING.md is a valid recording.
void documented_example_parses(void**) {
  const std::string doc = furrow_test::read_file(std::string(FURROW_SOURCE_DIR) + "/docs/RECORDING.md");
  const size_t start = doc.find("```\n");
  assert_true(start != std::string::npos);
  const size_t end = doc.find("```", start + 4);
  assert_true(end != std::string::npos);
  Recording r;
  std::string error;
  if (!parse_recording(doc.substr(start + 4, end - start - 4), r, error)) {
    print_error("docs/RECORDING.md example: %s\n", error.c_str());
    fail();
  }
  assert_int_equal(r.samples.size(), 6);
  assert_int_equal(r.samples[3].buttons, button_stylus);
}

// ------------------------------------------------------------------------------------------
// Parsing bad input: each case names the line the error must point at.

struct BadCase {
  const char* what;
  std::string text;
  int line;
  const char* message;  // a piece of the expected message
};

std::string with_samples(const std::string& samples) { return std::string(good_header) + samples; }

std::string without_line(const std::string& key) {
  std::string h = good_header;
  const size_t at = h.find("\n" + key + " ");
  const size_t end = h.find('\n', at + 1);
  return h.erase(at, end - at);
}

void rejects_bad_input_with_the_right_line(void**) {
  const std::string long_line(1 << 20, '7');
  const std::vector<BadCase> cases = {
      {"empty file", "", 1, "empty file"},
      {"only comments", "# a\n\n# b\n", 3, "no version line"},
      {"garbage first line", "hello world\n", 1, "not a Furrow pen recording"},
      {"binary garbage", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16), 1, "not a Furrow pen recording"},
      {"other version", "# c\nfurrow-pen 2\n", 2, "unsupported recording version 2"},
      {"version not a number", "furrow-pen one\n", 1, "is not a number"},
      {"version missing", "furrow-pen\n", 1, "'furrow-pen VERSION'"},
      {"missing field", without_line("tilt_y"), 7, "missing header field 'tilt_y'"},
      {"missing device", without_line("device"), 7, "missing header field 'device'"},
      {"duplicate field", "furrow-pen 1\ndevice a\nx 0 1 0\ny 0 1 0\nx 0 1 0\n", 5,
       "duplicate header field 'x' (first on line 3)"},
      {"unknown field", "furrow-pen 1\ncolour red\n", 2, "unknown header field 'colour'"},
      {"axis too few values", "furrow-pen 1\nx 0 100\n", 2, "expected 'x MIN MAX RESOLUTION'"},
      {"axis not a number", "furrow-pen 1\npressure 0 lots 0\n", 2, "'lots' is not an integer"},
      {"axis too big", "furrow-pen 1\ny 0 99999999999 0\n", 2, "does not fit in 32 bits"},
      {"axis min above max", "furrow-pen 1\ntilt_x 10 -10 0\n", 2, "minimum 10 is greater than maximum -10"},
      {"axis negative resolution", "furrow-pen 1\nx 0 10 -1\n", 2, "resolution -1 is negative"},
      {"samples with values", "furrow-pen 1\nsamples 3\n", 2, "'samples' takes no values"},
      {"sample inside header", "furrow-pen 1\ndevice a\n0 1 2 3 4 5 p r\n", 3, "sample line inside the header"},
      {"ends inside header", "furrow-pen 1\ndevice a\nx 0 1 0\n", 3, "ends inside the header"},
      {"device control char", "furrow-pen 1\ndevice a\x01z\n", 2, "control character"},
      {"too few fields", with_samples("0 1 2 3 4 5 p\n"), 9, "expected 8 fields"},
      {"too many fields", with_samples("0 1 2 3 4 5 p r extra\n"), 9, "found 9"},
      {"garbage sample line", with_samples("0 1 2 3 4 5 p r\nthe cat sat\n"), 10, "expected 8 fields"},
      {"non-numeric x", with_samples("0 12a 2 3 4 5 p r\n"), 9, "x: '12a' is not an integer"},
      {"float pressure", with_samples("0 1 2 0.5 4 5 p r\n"), 9, "pressure: '0.5' is not an integer"},
      {"plus sign", with_samples("+5 1 2 3 4 5 p r\n"), 9, "t_us: '+5' is not an integer"},
      {"x above range", with_samples("0 1001 0 0 0 0 p r\n"), 9, "x: '1001' is outside the device range 0..1000"},
      {"y below range", with_samples("0 0 -501 0 0 0 p r\n"), 9, "outside the device range -500..500"},
      {"pressure negative", with_samples("0 0 0 -1 0 0 p r\n"), 9, "pressure: '-1' is outside"},
      {"tilt out of range", with_samples("0 0 0 0 0 61 p r\n"), 9, "tilt_y: '61' is outside"},
      {"value beyond 64 bits", with_samples("0 99999999999999999999 0 0 0 0 p r\n"), 9, "outside the device range"},
      {"time beyond 64 bits", with_samples("99999999999999999999 0 0 0 0 0 p r\n"), 9, "t_us: '99999999999999999999' is too large"},
      {"negative time", with_samples("-1 0 0 0 0 0 p r\n"), 9, "t_us: -1 is negative"},
      {"time backwards", with_samples("10 0 0 0 0 0 p r\n# note\n20 0 0 0 0 0 p r\n19 0 0 0 0 0 p r\n"), 12,
       "earlier than the previous sample's 20"},
      {"unknown tool", with_samples("0 0 0 0 0 0 q r\n"), 9, "unknown tool 'q'"},
      {"tool as word", with_samples("0 0 0 0 0 0 pen r\n"), 9, "unknown tool 'pen'"},
      {"unknown flag", with_samples("0 0 0 0 0 0 p rz\n"), 9, "unknown flag 'z' in 'rz'"},
      {"dash with flags", with_samples("0 0 0 0 0 0 p r-\n"), 9, "unknown flag '-'"},
      {"repeated flag", with_samples("0 0 0 0 0 0 p rdr\n"), 9, "'r' given twice"},
      {"long line", with_samples("0 0 0 0 0 0 p r\n" + long_line + "\n"), 10, "line too long"},
      {"long line without newline", "furrow-pen 1\n" + long_line, 2, "line too long"},
      {"CRLF garbage", "furrow-pen 1\r\ndevice a\r\nx 0 1 0 z\r\n", 3, "found 4 values"},
      {"NUL in a sample", with_samples(std::string("0 0 0 0 0 0 p r\0\n", 17)), 9, "unknown flag '\\x00'"},
  };
  // The same text as a file, read a chunk at a time (what replay does): the same line and problem.
  const std::string dir = furrow_test::make_temp_dir("test-replay");
  const std::string path = dir + "/bad.fpen";
  for (const BadCase& c : cases) {
    Recording r;
    std::string error;
    const bool ok = parse_recording(c.text, r, error);
    const std::string prefix = std::to_string(c.line) + ": ";
    furrow_test::write_text(path, c.text);
    PenDeviceInfo info;
    uint64_t samples = 0;
    std::string streamed;
    const bool streamed_ok = validate_recording_file(path, info, samples, streamed);
    const std::string streamed_prefix = path + ":" + prefix;
    if (ok || error.compare(0, prefix.size(), prefix) != 0 || error.find(c.message) == std::string::npos ||
        error.find('\n') != std::string::npos || streamed_ok ||
        streamed.compare(0, streamed_prefix.size(), streamed_prefix) != 0 || streamed.find(c.message) == std::string::npos) {
      print_error("case '%s': got %s '%s' / streamed '%s', expected '%s%s'\n", c.what, ok ? "success" : "error",
                  error.c_str(), streamed.c_str(), prefix.c_str(), c.message);
      fail();
    }
  }
  furrow_test::remove_tree(dir);
}

// Read a chunk at a time, a file gives exactly the samples the whole-text parser gives, and a
// replay of it plays them all, on the same clock.
void streamed_file_equals_whole_parse(void**) {
  Recording whole;
  std::string error;
  assert_true(load_recording(demo_path, whole, error));
  RecordingReader reader;
  assert_true(reader.open(demo_path, error));
  assert_true(reader.info() == whole.info);
  std::vector<PenSample> streamed;
  PenSample s;
  while (reader.next(s)) streamed.push_back(s);
  assert_true(reader.error().empty());
  assert_true(streamed == whole.samples);
  ReplayOptions o;
  o.max_samples_per_read = 100;
  auto a = make_replay_source(whole, o);
  auto b = open_replay_file(demo_path, o, error);
  assert_non_null(b.get());
  for (int64_t now = 0; now < 30'000'000; now += 16'667) {
    std::vector<PenSample> from_a, from_b;
    const SourceState sa = a->read(from_a, now), sb = b->read(from_b, now);
    assert_true(sa == sb);
    assert_true(from_a == from_b);
    assert_true(a->next_due_us() == b->next_due_us());
  }
}

// Cutting a valid file anywhere never crashes and either parses or names a line within it.
void truncated_files_fail_cleanly(void**) {
  std::string text = with_samples("0 0 0 0 0 0 p r\n5000 10 -20 300 5 -5 p rd1\n10000 1000 500 1023 60 -60 e rd\n");
  for (size_t cut = 0; cut <= text.size(); ++cut) {
    Recording r;
    std::string error;
    if (!parse_recording(std::string_view(text).substr(0, cut), r, error)) {
      const long line = std::strtol(error.c_str(), nullptr, 10);
      assert_true(line >= 1 && line <= 11);
    }
  }
  // Every single byte replaced by garbage: no crash, and a message with a line number if rejected.
  for (size_t i = 0; i < text.size(); ++i) {
    for (char g : {'\0', 'x', '-', '\n', '9'}) {
      std::string t = text;
      t[i] = g;
      Recording r;
      std::string error;
      if (!parse_recording(t, r, error)) assert_true(std::strtol(error.c_str(), nullptr, 10) >= 1);
    }
  }
}

// ------------------------------------------------------------------------------------------
// Round trip

void random_samples_round_trip(void**) {
  std::mt19937_64 rng(20240611);
  auto uniform = [&](int64_t lo, int64_t hi) { return lo + int64_t(rng() % uint64_t(hi - lo + 1)); };
  const std::string printable = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789 -_()/#.:,\xc3\xa9";
  for (int round = 0; round < 40; ++round) {
    Recording r;
    std::string name;
    const int len = int(uniform(0, 40));
    for (int i = 0; i < len; ++i) name += printable[size_t(uniform(0, int64_t(printable.size()) - 1))];
    while (!name.empty() && name.back() == ' ') name.pop_back();
    while (!name.empty() && name.front() == ' ') name.erase(0, 1);
    if (!name.empty() && (unsigned char)name.back() == 0xc3) name.pop_back();
    r.info.name = name;
    AxisRange* axes[5] = {&r.info.x, &r.info.y, &r.info.pressure, &r.info.tilt_x, &r.info.tilt_y};
    for (AxisRange* a : axes) {
      switch (round % 4) {
        case 0: *a = {INT32_MIN, INT32_MAX, int32_t(uniform(0, INT32_MAX))}; break;
        case 1: *a = {0, 0, 0}; break;  // an axis the device does not have
        default: {
          const int64_t lo = uniform(-100000, 100000);
          *a = {int32_t(lo), int32_t(lo + uniform(0, 100000)), int32_t(uniform(0, 5000))};
        }
      }
    }
    int64_t t = round == 3 ? INT64_MAX - 1000000 : uniform(0, 1 << 20);
    const int n = int(uniform(0, 300));
    for (int i = 0; i < n; ++i) {
      PenSample s;
      t += uniform(0, round == 3 ? 2000 : 10000);
      s.t_us = t;
      s.x = int32_t(uniform(r.info.x.min, r.info.x.max));
      s.y = int32_t(uniform(r.info.y.min, r.info.y.max));
      s.pressure = int32_t(uniform(r.info.pressure.min, r.info.pressure.max));
      s.tilt_x = int32_t(uniform(r.info.tilt_x.min, r.info.tilt_x.max));
      s.tilt_y = int32_t(uniform(r.info.tilt_y.min, r.info.tilt_y.max));
      s.tool = PenTool(uniform(0, 2));
      s.buttons = uint32_t(uniform(0, 7));
      s.in_proximity = uniform(0, 1) != 0;
      s.tip_down = uniform(0, 1) != 0;
      r.samples.push_back(s);
    }
    std::string text = format_recording_header(r.info);
    for (const PenSample& s : r.samples) text += format_sample(s);
    Recording back;
    std::string error;
    if (!parse_recording(text, back, error)) {
      print_error("round %d: %s\n", round, error.c_str());
      fail();
    }
    assert_true(back.info == r.info);
    assert_int_equal(back.samples.size(), r.samples.size());
    for (size_t i = 0; i < r.samples.size(); ++i) assert_true(back.samples[i] == r.samples[i]);
    // And the text itself is stable: formatting what was parsed gives the same bytes.
    std::string again = format_recording_header(back.info);
    for (const PenSample& s : back.samples) again += format_sample(s);
    assert_true(again == text);
  }
}

void format_is_one_readable_line_per_sample(void**) {
  PenSample s = pen_sample(12345, 22352, -13970, 4096, true, true);
  s.tilt_x = 20;
  s.tilt_y = -15;
  s.buttons = button_stylus2;
  assert_string_equal(format_sample(s).c_str(), "12345 22352 -13970 4096 20 -15 p rd2\n");
  assert_string_equal(format_sample(PenSample{}).c_str(), "0 0 0 0 0 0 - -\n");
  // Names are cleaned so the header stays one line per field and parses.
  PenDeviceInfo info = test_info();
  info.name = "  bad\nname\twith\x7f controls  ";
  Recording r;
  std::string error;
  assert_true(parse_recording(format_recording_header(info), r, error));
  assert_string_equal(r.info.name.c_str(), "bad name with  controls");
  info.name = std::string(100000, 'n');
  assert_true(parse_recording(format_recording_header(info), r, error));
  assert_int_equal(r.info.name.size(), 256);
}

// ------------------------------------------------------------------------------------------
// Writer

void writer_renames_on_close_and_reads_back(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-replay");
  const std::string path = dir + "/session.fpen";
  RecordingWriter w;
  std::string error;
  assert_true(w.open(path, test_info(), error));
  assert_true(w.is_open());
  std::vector<PenSample> written;
  for (int i = 0; i < 50; ++i) {
    PenSample s = pen_sample(1000 + 5000 * i, 10 * i, -250 + 7 * i, i < 10 ? 0 : 20 * i, true, i >= 10 && i < 40);
    s.buttons = i % 7 == 0 ? button_stylus : 0;
    assert_true(w.write(s));
    written.push_back(s);
  }
  assert_true(w.sync());
  // While recording, only the temporary file exists, and it already holds every sample.
  assert_int_equal(access(path.c_str(), F_OK), -1);
  const std::vector<std::string> during = furrow_test::dir_entries(dir);
  assert_int_equal(during.size(), 1);
  assert_true(during[0].find("session.fpen.") == 0);
  assert_true(during[0].size() > 8 && during[0].compare(during[0].size() - 8, 8, ".partial") == 0);
  assert_string_equal((dir + "/" + during[0]).c_str(), w.temp_path().c_str());
  Recording partial;
  assert_true(load_recording(w.temp_path(), partial, error));
  assert_int_equal(partial.samples.size(), 50);

  assert_true(w.close(error));
  assert_false(w.is_open());
  const std::vector<std::string> after = furrow_test::dir_entries(dir);
  assert_int_equal(after.size(), 1);
  assert_string_equal(after[0].c_str(), "session.fpen");
  Recording back;
  assert_true(load_recording(path, back, error));
  assert_true(back.info == test_info());
  assert_int_equal(back.samples.size(), written.size());
  for (size_t i = 0; i < written.size(); ++i) assert_true(back.samples[i] == written[i]);
  assert_false(w.close(error));  // nothing open any more
  furrow_test::remove_tree(dir);
}

void writer_keeps_the_file_parseable(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-replay");
  const std::string path = dir + "/clamped.fpen";
  {
    RecordingWriter w;
    std::string error;
    assert_true(w.open(path, test_info(), error));
    assert_true(w.write_comment("visitor 17\nsecond line"));
    assert_true(w.write(pen_sample(-5, -10, 900, 5000, true, true)));  // all out of range
    assert_true(w.write(pen_sample(100, 10, 0, 10, true, true)));
    assert_true(w.write(pen_sample(50, 20, 0, 10, true, true)));  // goes back in time
    // No close(): the destructor keeps what was written.
  }
  Recording r;
  std::string error;
  assert_true(load_recording(path, r, error));
  assert_int_equal(r.samples.size(), 3);
  assert_int_equal(r.samples[0].t_us, 0);
  assert_int_equal(r.samples[0].x, 0);
  assert_int_equal(r.samples[0].y, 500);
  assert_int_equal(r.samples[0].pressure, 1023);
  assert_int_equal(r.samples[2].t_us, 100);
  assert_int_equal(r.samples[2].x, 20);
  assert_true(furrow_test::read_file(path).find("\n# visitor 17 second line\n") != std::string::npos);
  furrow_test::remove_tree(dir);
}

void writer_reports_errors(void**) {
  RecordingWriter w;
  std::string error;
  assert_false(w.open("/nonexistent-dir-furrow/x.fpen", test_info(), error));
  assert_true(error.find("/nonexistent-dir-furrow/x.fpen") == 0);
  PenDeviceInfo bad = test_info();
  bad.pressure = {10, 0, 0};
  const std::string dir = furrow_test::make_temp_dir("test-replay");
  assert_false(w.open(dir + "/bad.fpen", bad, error));
  assert_true(error.find("invalid pressure range") != std::string::npos);
  assert_true(furrow_test::dir_entries(dir).empty());
  assert_false(w.write(PenSample{}));  // not open
  assert_true(w.open(dir + "/a.fpen", test_info(), error));
  assert_false(w.open(dir + "/b.fpen", test_info(), error));  // one at a time
  assert_true(w.close(error));
  furrow_test::remove_tree(dir);
}

// A full disk (here: the file size limit) stops the recording, but what was written before is
// kept, renamed into place and valid.
void writer_survives_a_full_disk(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-replay");
  const std::string path = dir + "/full.fpen";
  const int status = exit_status_of_child([&] {
    signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{3000, 3000};
    if (setrlimit(RLIMIT_FSIZE, &limit) != 0) _exit(10);
    RecordingWriter w;
    std::string error;
    if (!w.open(path, test_info(), error)) _exit(11);
    int failures = 0;
    for (int i = 0; i < 1000; ++i) failures += w.write(pen_sample(5000 * i, i, 0, i, true, true)) ? 0 : 1;
    if (failures == 0 || w.error().find("write failed after") == std::string::npos) _exit(12);
    if (w.close(error)) _exit(13);  // close reports the earlier failure
    if (error.find("samples before it are kept in " + path) == std::string::npos) _exit(14);
    _exit(0);
  });
  assert_int_equal(status, 0);
  Recording r;
  std::string error;
  assert_true(load_recording(path, r, error));
  assert_true(r.samples.size() > 10 && r.samples.size() < 1000);
  for (size_t i = 0; i < r.samples.size(); ++i) assert_int_equal(r.samples[i].x, int32_t(i));
  assert_int_equal(furrow_test::dir_entries(dir).size(), 1);
  furrow_test::remove_tree(dir);
}

// A recorder that dies mid-recording leaves a temporary file that is a valid recording.
void interrupted_recording_keeps_its_samples(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-replay");
  const std::string path = dir + "/crash.fpen";
  const int status = exit_status_of_child([&] {
    RecordingWriter w;
    std::string error;
    if (!w.open(path, test_info(), error)) _exit(3);
    for (int i = 0; i < 300; ++i) w.write(pen_sample(5000 * i, i, 0, i, true, i % 50 > 10));
    _exit(0);  // no close, no destructors: like a crash or a power cut of the process
  });
  assert_int_equal(status, 0);
  assert_int_equal(access(path.c_str(), F_OK), -1);  // never renamed
  const std::vector<std::string> left = furrow_test::dir_entries(dir);
  assert_int_equal(left.size(), 1);
  Recording r;
  std::string error;
  assert_true(load_recording(dir + "/" + left[0], r, error));
  assert_int_equal(r.samples.size(), 300);
  assert_int_equal(r.samples[299].x, 299);
  furrow_test::remove_tree(dir);
}

void load_names_the_file(void**) {
  Recording r;
  std::string error;
  assert_false(load_recording("/nonexistent/furrow.fpen", r, error));
  assert_true(error.find("/nonexistent/furrow.fpen: cannot open") == 0);
  assert_false(load_recording("/tmp", r, error));
  assert_string_equal(error.c_str(), "/tmp: is a directory, not a regular file");
  const std::string dir = furrow_test::make_temp_dir("test-replay");
  furrow_test::write_text(dir + "/bad.fpen", with_samples("0 0 0 0 0 0 p r\n1 2 3\n"));
  assert_false(load_recording(dir + "/bad.fpen", r, error));
  assert_true(error.find(dir + "/bad.fpen:10: expected 8 fields") == 0);
  furrow_test::remove_tree(dir);
}

// ------------------------------------------------------------------------------------------
// Replay

Recording timed_recording(const std::vector<int64_t>& times) {
  Recording r;
  r.info = test_info();
  int i = 0;
  for (int64_t t : times) r.samples.push_back(pen_sample(t, i++, 0, 0, true, false));
  return r;
}

void realtime_replay_keeps_the_recorded_pace(void**) {
  auto src = make_replay_source(timed_recording({1000, 1000, 6000, 20000, 20000}), ReplayPace::realtime);
  assert_true(src->info() == test_info());
  assert_int_equal(src->poll_fd(), -1);
  std::vector<PenSample> out;
  const int64_t start = 7000000;  // any clock: only differences count
  assert_true(src->read(out, start) == SourceState::active);
  assert_int_equal(out.size(), 2);  // both first samples are due at once
  assert_int_equal(out[0].t_us, 1000);  // the recorded timestamps are kept
  assert_true(src->read(out, start + 4999) == SourceState::active);
  assert_int_equal(out.size(), 2);
  assert_true(src->read(out, start + 5000) == SourceState::active);
  assert_int_equal(out.size(), 3);
  assert_true(src->read(out, start + 18999) == SourceState::active);
  assert_int_equal(out.size(), 3);
  assert_true(src->read(out, start + 19000) == SourceState::finished);
  assert_int_equal(out.size(), 5);
  assert_true(src->read(out, start + 100000) == SourceState::finished);
  assert_int_equal(out.size(), 5);
  for (int i = 0; i < 5; ++i) assert_int_equal(out[size_t(i)].x, i);
  assert_string_equal(src->error().c_str(), "");
}

void realtime_replay_never_early_never_late(void**) {
  std::mt19937 rng(7);
  std::vector<int64_t> times;
  int64_t t = 123456789;
  for (int i = 0; i < 3000; ++i) times.push_back(t += rng() % 9000);
  auto src = make_replay_source(timed_recording(times), ReplayPace::realtime, 100000);
  std::vector<PenSample> out;
  int64_t now = -50000000;  // a negative clock is fine too
  const int64_t start = now;
  SourceState state = SourceState::active;
  int reads = 0;
  while (state != SourceState::finished) {
    const size_t before = out.size();
    state = src->read(out, now);
    const int64_t elapsed = now - start;
    for (size_t i = before; i < out.size(); ++i) assert_true(out[i].t_us - times[0] <= elapsed);  // not early
    // Not late: everything due was handed over.
    if (out.size() < times.size()) assert_true(times[out.size()] - times[0] > elapsed);
    now += rng() % 20000;
    assert_true(++reads < 100000);
  }
  assert_int_equal(out.size(), times.size());
}

void fast_replay_delivers_everything_in_chunks(void**) {
  std::vector<int64_t> times;
  for (int i = 0; i < 10000; ++i) times.push_back(int64_t(i) * 5000);
  auto src = make_replay_source(timed_recording(times), ReplayPace::fast, 2048);
  std::vector<PenSample> out;
  std::vector<size_t> chunks;
  SourceState state = SourceState::active;
  while (state == SourceState::active) {
    const size_t before = out.size();
    state = src->read(out, 0);  // the clock does not move: fast does not wait for it
    chunks.push_back(out.size() - before);
  }
  assert_true(state == SourceState::finished);
  assert_int_equal(chunks.size(), 5);
  for (int i = 0; i < 4; ++i) assert_int_equal(chunks[size_t(i)], 2048);
  assert_int_equal(chunks[4], 10000 - 4 * 2048);
  assert_int_equal(out.size(), 10000);
  for (size_t i = 0; i < out.size(); ++i) assert_int_equal(out[i].t_us, times[i]);
  assert_true(src->read(out, 0) == SourceState::finished);
  assert_int_equal(out.size(), 10000);
}

void realtime_replay_is_bounded_after_a_stall(void**) {
  std::vector<int64_t> times(5000, 0);
  auto src = make_replay_source(timed_recording(times), ReplayPace::realtime, 1000);
  std::vector<PenSample> out;
  assert_true(src->read(out, 0) == SourceState::active);
  assert_int_equal(out.size(), 1000);
}

void empty_replay_is_finished_at_once(void**) {
  auto src = make_replay_source(timed_recording({}), ReplayPace::realtime);
  std::vector<PenSample> out;
  assert_true(src->read(out, 0) == SourceState::finished);
  assert_true(out.empty());
}

// A tablet's frame controls play on the samples' clock, long pauses cut alike; a recording of
// frame controls only (no pen samples) plays them all before it finishes.
void pad_events_replay_on_the_samples_clock(void**) {
  Recording r = timed_recording({1000, 6000, 9000000});
  r.pad_events = {{3000, PadControl::button, 1, 1}, {4000, PadControl::button, 1, 0}, {8000000, PadControl::dial, 1, -2}};
  ReplayOptions o;
  o.pace = ReplayPace::realtime;
  o.max_pause_us = 1000000;
  auto src = make_replay_source(r, o);
  std::vector<PenSample> out;
  std::vector<PadEvent> pad;
  assert_true(src->read(out, 0) == SourceState::active);
  src->read_pad(pad);
  assert_int_equal(out.size(), 1);
  assert_true(pad.empty());
  assert_int_equal(src->next_due_us(), 2000);
  assert_true(src->read(out, 3000) == SourceState::active);
  src->read_pad(pad);
  assert_int_equal(pad.size(), 2);
  assert_true(pad[1] == r.pad_events[1]);
  assert_int_equal(out.size(), 1);
  assert_true(src->read(out, 5000) == SourceState::active);
  assert_int_equal(out.size(), 2);
  // 6000 -> 8000000 is cut to a second, and 8000000 -> 9000000 is one: the dial at 1.005 s.
  assert_int_equal(src->next_due_us(), 1005000);
  assert_true(src->read(out, 1004999) == SourceState::active);
  src->read_pad(pad);
  assert_int_equal(pad.size(), 2);
  assert_true(src->read(out, 1005000) == SourceState::active);
  src->read_pad(pad);
  assert_int_equal(pad.size(), 3);
  assert_true(src->read(out, 2005000) == SourceState::finished);
  assert_int_equal(out.size(), 3);
  pad.clear();
  src->read_pad(pad);
  assert_true(pad.empty());  // each event once

  Recording frame_only;
  frame_only.info = test_info();
  frame_only.pad_events = {{500, PadControl::button, 2, 1}, {900, PadControl::button, 2, 0}};
  auto buttons = make_replay_source(frame_only, ReplayPace::realtime);
  assert_true(buttons->read(out, 0) == SourceState::active);
  assert_true(buttons->read(out, 400) == SourceState::finished);
  buttons->read_pad(pad);
  assert_int_equal(pad.size(), 2);
  assert_int_equal(out.size(), 3);
}

// ------------------------------------------------------------------------------------------
// Source specs (hal/input): one parser, then the backend it names

void opens_replay_specs(void**) {
  std::string error;
  for (const std::string& spec : {"replay:" + demo_path, demo_path}) {
    ReplayOptions o;
    o.pace = ReplayPace::fast;
    auto src = input::open_source(spec, input::DeviceOptions{}, o, error);
    assert_non_null(src.get());
    Recording direct;
    assert_true(load_recording(demo_path, direct, error));
    assert_true(src->info() == direct.info);
    std::vector<PenSample> out;
    while (src->read(out, 0) == SourceState::active) {
    }
    assert_int_equal(out.size(), direct.samples.size());
  }
}

void rejects_bad_specs_with_one_line(void**) {
  struct Case {
    std::string spec;
    std::string message;
  };
  const std::string dir = furrow_test::make_temp_dir("test-replay");
  furrow_test::write_text(dir + "/broken.fpen", "furrow-pen 1\ndevice x\n");
  const std::vector<Case> cases = {
      {"", "empty pen source"},
      {"replay:", "replay:: expected replay:FILE"},
      {"replay:/nonexistent/x.fpen", "/nonexistent/x.fpen: cannot open"},
      {"/nonexistent/y.fpen", "/nonexistent/y.fpen: cannot open"},
      {"replay:" + dir + "/broken.fpen", dir + "/broken.fpen:2: the file ends inside the header"},
      {"replay:" + dir, "is a directory"},
      {"bluetooth:00:11", "bluetooth:00:11: unknown pen source 'bluetooth'"},
      {"evdev:", "expected evdev or evdev:PATH"},
      {"hidapi:wacom", "hidapi:wacom: expected hidapi or hidapi:VID:PID"},
      {"libusb:12345:1", "expected libusb or libusb:VID:PID"},
      {"auto:x", "'auto' takes no argument"},
      {"replay:bad\nname", "bad?name"},
  };
  for (const Case& c : cases) {
    std::string error;
    auto src = input::open_source(c.spec, input::DeviceOptions{}, ReplayOptions{}, error);
    if (src || error.find(c.message) == std::string::npos || error.find('\n') != std::string::npos) {
      print_error("spec '%s': got '%s', expected '%s'\n", c.spec.c_str(), error.c_str(), c.message.c_str());
      fail();
    }
  }
  furrow_test::remove_tree(dir);
}

// The parsed spec says what it names, so a caller can tell a tablet (waited for) from a
// recording (refused when bad) before opening anything.
void parses_specs_into_their_parts(void**) {
  struct Case {
    const char* text;
    input::SourceKind kind;
    const char* path;
    uint16_t vendor, product;
  };
  const Case cases[] = {
      {"auto", input::SourceKind::automatic, "", 0, 0},
      {"evdev", input::SourceKind::evdev, "", 0, 0},
      {"evdev:/dev/input/event7", input::SourceKind::evdev, "/dev/input/event7", 0, 0},
      {"hidapi", input::SourceKind::hidapi, "", 0, 0},
      {"hidapi:056a:00B9", input::SourceKind::hidapi, "", 0x056a, 0x00b9},
      {"libusb:256c:6d", input::SourceKind::libusb, "", 0x256c, 0x006d},
      {"replay:a.fpen", input::SourceKind::replay, "a.fpen", 0, 0},
      {"visit.fpen", input::SourceKind::replay, "visit.fpen", 0, 0},
      {"replay", input::SourceKind::replay, "replay", 0, 0},
  };
  for (const Case& c : cases) {
    input::SourceSpec spec;
    std::string error;
    assert_true(input::parse_source_spec(c.text, spec, error));
    assert_true(spec.kind == c.kind);
    assert_string_equal(spec.path.c_str(), c.path);
    assert_int_equal(spec.vendor, c.vendor);
    assert_int_equal(spec.product, c.product);
    assert_string_equal(spec.text.c_str(), c.text);
    assert_true(spec.is_device() == (c.kind != input::SourceKind::replay));
  }
  // Malformed device specs are refused by the parser itself, before any device is looked for.
  for (const char* bad : {"hidapi:zzzz:1", "libusb:12345:1", "hidapi:zz:zz", "evdev:", "auto:1", "hidapi:056a"}) {
    input::SourceSpec spec;
    std::string error;
    assert_false(input::parse_source_spec(bad, spec, error));
    assert_true(error.rfind(bad, 0) == 0);
  }
}

// Device specs go to the device backends (hal/input), never to the recording or unknown-spec
// paths. Without a tablet each either fails with one line, or gives a source that waits for a
// device.
void device_specs_reach_their_backends(void**) {
  for (const char* spec : {"evdev", "evdev:/dev/input/event-furrow-none", "hidapi", "hidapi:056a:00b9", "libusb:056a:0374"}) {
    std::string error;
    auto src = input::open_source(spec, input::DeviceOptions{}, ReplayOptions{}, error);
    if (src) continue;
    // The wording is the backend's; here only that it is one line from the device side.
    if (error.empty() || error.find('\n') != std::string::npos ||
        error.find("unknown pen source") != std::string::npos || error.find("not a Furrow pen recording") != std::string::npos) {
      print_error("spec '%s': unexpected error '%s'\n", spec, error.c_str());
      fail();
    }
  }
}

// ------------------------------------------------------------------------------------------
// The bundled demo

void demo_tool_regenerates_the_committed_file(void**) {
  const std::string dir = furrow_test::make_temp_dir("test-replay");
  const std::string out = dir + "/demo.fpen";
  assert_int_equal(furrow_test::run_program({FURROW_MAKE_DEMO, out}).status, 0);
  const std::string fresh = furrow_test::read_file(out);
  const std::string committed = furrow_test::read_file(demo_path);
  assert_true(committed.size() > 1000);
  if (fresh != committed) {
    size_t line = 1, i = 0;
    while (i < fresh.size() && i < committed.size() && fresh[i] == committed[i]) line += fresh[i++] == '\n';
    print_error("data/demo.fpen differs from furrow-make-demo's output from line %zu on; "
                "regenerate it with the furrow-update-demo target\n", line);
    fail();
  }
  assert_int_equal(furrow_test::run_program({FURROW_MAKE_DEMO}).status, 2);  // usage error
  assert_int_equal(furrow_test::run_program({FURROW_MAKE_DEMO, "/nonexistent/dir/demo.fpen"}).status, 1);
  furrow_test::remove_tree(dir);
}

void demo_is_a_plausible_session(void**) {
  Recording r;
  std::string error;
  assert_true(load_recording(demo_path, r, error));
  const auto& s = r.samples;
  assert_true(s.size() > 2000 && s.size() < 6000);
  const int64_t duration = s.back().t_us - s.front().t_us;
  assert_true(duration >= 15000000 && duration <= 25000000);
  assert_true(r.info.x.max > 40000 && r.info.y.max > 25000 && r.info.pressure.max >= 2047);

  // 200 Hz while the pen is in range; gaps only where it left proximity.
  for (size_t i = 1; i < s.size(); ++i)
    if (s[i - 1].in_proximity && s[i].in_proximity) assert_int_equal(s[i].t_us - s[i - 1].t_us, 5000);
  assert_true(s.front().in_proximity && !s.front().tip_down);
  assert_false(s.back().in_proximity);

  // Each stroke swells in and tapers out; between strokes the pen hovers.
  int strokes = 0;
  size_t i = 0;
  while (i < s.size()) {
    if (!s[i].tip_down) {
      if (s[i].in_proximity) assert_int_equal(s[i].pressure, 0);
      ++i;
      continue;
    }
    size_t j = i;
    int32_t peak = 0;
    while (j < s.size() && s[j].tip_down) peak = std::max(peak, s[j++].pressure);
    ++strokes;
    assert_true(j - i >= 40);  // at least 0.2 s
    assert_true(peak > r.info.pressure.max / 2);
    assert_true(s[i].pressure < peak / 3);
    assert_true(s[j - 1].pressure < peak / 3);
    assert_true(j < s.size() && s[j].in_proximity);  // hovering after the stroke
    i = j;
  }
  assert_true(strokes >= 8);
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(parses_a_hand_written_recording),
      cmocka_unit_test(accepts_a_header_without_samples_and_a_byte_order_mark),
      cmocka_unit_test(documented_example_parses),
      cmocka_unit_test(rejects_bad_input_with_the_right_line),
      cmocka_unit_test(streamed_file_equals_whole_parse),
      cmocka_unit_test(truncated_files_fail_cleanly),
      cmocka_unit_test(random_samples_round_trip),
      cmocka_unit_test(format_is_one_readable_line_per_sample),
      cmocka_unit_test(writer_renames_on_close_and_reads_back),
      cmocka_unit_test(writer_keeps_the_file_parseable),
      cmocka_unit_test(writer_reports_errors),
      cmocka_unit_test(writer_survives_a_full_disk),
      cmocka_unit_test(interrupted_recording_keeps_its_samples),
      cmocka_unit_test(load_names_the_file),
      cmocka_unit_test(realtime_replay_keeps_the_recorded_pace),
      cmocka_unit_test(realtime_replay_never_early_never_late),
      cmocka_unit_test(fast_replay_delivers_everything_in_chunks),
      cmocka_unit_test(realtime_replay_is_bounded_after_a_stall),
      cmocka_unit_test(empty_replay_is_finished_at_once),
      cmocka_unit_test(pad_events_replay_on_the_samples_clock),
      cmocka_unit_test(opens_replay_specs),
      cmocka_unit_test(rejects_bad_specs_with_one_line),
      cmocka_unit_test(parses_specs_into_their_parts),
      cmocka_unit_test(device_specs_reach_their_backends),
      cmocka_unit_test(demo_tool_regenerates_the_committed_file),
      cmocka_unit_test(demo_is_a_plausible_session),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
