// What the commands do with the files they are given, tried as a hostile user would: an output
// is never one of the inputs (by device and inode, whatever the path says), a device or FIFO is
// never replaced, nothing is left half-written or behind after an error, an input that is not a
// regular file is refused at once, a recording's pauses and a malformed pen spec never hang the
// kiosk, every malformed option value exits 2, and the motif language means one thing.
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "tests/support/files.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

#include "tests/support/cli.hpp"
#include "tests/support/sanitizer.hpp"

namespace {

using furrow_test::contains;
using furrow_test::expect_one_line_error;
using furrow_test::RunResult;

const std::string source = FURROW_SOURCE_DIR;
const std::string shared = FURROW_SHARED_DATA;
const std::string evemu_events = shared + "/evemu/Wacom_Intuos4_6x9.stylus-tap.events";
const std::string evemu_desc = shared + "/evemu/Wacom_Intuos4_6x9_Pen.desc";

std::string g_dir;

RunResult run(const std::vector<std::string>& args, int timeout_s = 120) {
  return furrow_test::run_furrow(args, furrow_test::headless, timeout_s);
}

std::string copy_of(const std::string& from, const std::string& name) {
  const std::string to = g_dir + "/" + name;
  furrow_test::write_text(to, furrow_test::read_file(from));
  return to;
}

// The temporaries of an output (PATH.tmp-...) in its folder.
size_t temporaries_of(const std::string& dir, const std::string& name) {
  size_t n = 0;
  for (const std::string& e : furrow_test::dir_entries(dir)) n += e.rfind(name + ".tmp-", 0) == 0;
  return n;
}

// 1. The output is one of the inputs: refused before anything is written, the input intact.
void an_output_is_never_an_input(void**) {
  const std::string rec = copy_of(source + "/data/demo.fpen", "r.fpen");
  const std::string rec_text = furrow_test::read_file(rec);
  expect_one_line_error(run({"render", "--model", "builtin:sphere", "--size", "160x100", "--replay", rec, "-o", rec}),
                        "is the input", 1);
  expect_one_line_error(run({"motif", "from-recording", rec, "-o", rec}), "is the input", 1);
  assert_true(furrow_test::read_file(rec) == rec_text);

  const std::string fvol = g_dir + "/s.fvol";
  assert_int_equal(run({"volume", "from-function", "sphere", "--res", "16", "-o", fvol}).status, 0);
  const std::string fvol_bytes = furrow_test::read_file(fvol);
  expect_one_line_error(run({"render", "--model", fvol, "--size", "160x100", "-o", fvol}), "is the input", 1);
  assert_true(furrow_test::read_file(fvol) == fvol_bytes);

  const std::string events = copy_of(evemu_events, "a.events");
  copy_of(evemu_desc, "a.desc");
  const std::string events_text = furrow_test::read_file(events);
  expect_one_line_error(run({"import", events, "--desc", g_dir + "/a.desc", "-o", events}), "is the input", 1);
  expect_one_line_error(run({"import", events, "--desc", g_dir + "/a.desc", "-o", g_dir + "/a.desc"}), "is the input", 1);
  assert_true(furrow_test::read_file(events) == events_text);

  const std::string motif = g_dir + "/m.txt";
  furrow_test::write_text(motif, "axiom: F+F+F+F\nangle: 90\n");
  expect_one_line_error(run({"hatch", "--model", "builtin:sphere", "--size", "160x100", "--motif", motif, "-o", motif}),
                        "is the input", 1);
  assert_true(furrow_test::read_file(motif) == "axiom: F+F+F+F\nangle: 90\n");
  // Two outputs that are one file.
  expect_one_line_error(run({"hatch", "--model", "builtin:sphere", "--size", "160x100", "-o", g_dir + "/h.x", "--svg",
                             g_dir + "/./h.x"}),
                        "two outputs", 1);
  assert_int_equal(furrow_test::dir_entries(g_dir).size(), 5);  // nothing new

  // The same file by another path: ./ and a link.
  const std::string scan = g_dir + "/a.xyz";
  furrow_test::write_text(scan, "0 0 0\n1 0 0\n0 1 0\n0 0 1\n");
  const std::string link = g_dir + "/link.xyz";
  assert_int_equal(symlink(scan.c_str(), link.c_str()), 0);
  expect_one_line_error(run({"volume", "build", scan, "-o", g_dir + "/./a.xyz"}), "is the input", 1);
  expect_one_line_error(run({"volume", "build", scan, "-o", link}), "is the input", 1);
  assert_true(furrow_test::read_file(scan) == "0 0 0\n1 0 0\n0 1 0\n0 0 1\n");
}

// 2. A device node or FIFO given as output is refused, never replaced; "-" is the stream.
void devices_and_fifos_are_never_replaced(void**) {
  // A device node of our own (as root; /dev/null itself would be the victim of a regression).
  const std::string node = g_dir + "/null-node";
  struct stat st {};
  if (mknod(node.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0) {
    expect_one_line_error(run({"render", "--model", "builtin:sphere", "--size", "160x100", "-o", node}), "is a device", 1);
    assert_int_equal(lstat(node.c_str(), &st), 0);
    assert_true(S_ISCHR(st.st_mode));
    unlink(node.c_str());
  }
  const std::string fifo = g_dir + "/out-fifo";
  assert_int_equal(mkfifo(fifo.c_str(), 0600), 0);
  expect_one_line_error(run({"render", "--model", "builtin:sphere", "--size", "160x100", "-o", fifo}), "is a FIFO", 1);
  assert_int_equal(lstat(fifo.c_str(), &st), 0);
  assert_true(S_ISFIFO(st.st_mode));
  unlink(fifo.c_str());
  // To standard output: the PNG is the stream (the hash line goes there too, after it).
  const RunResult r = run({"render", "--model", "builtin:sphere", "--size", "160x100", "-o", "-"});
  assert_int_equal(r.status, 0);
  assert_true(r.out.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
}

// 3. An error leaves no output behind, and no temporary.
void errors_leave_nothing_behind(void**) {
  const std::string dir = g_dir + "/leave";
  mkdir(dir.c_str(), 0755);
  // A disk that fills (the file size limit stands in for it): no truncated recording.
  signal(SIGXFSZ, SIG_IGN);  // inherited by the child: the write fails instead of killing it
  rlimit saved {};
  getrlimit(RLIMIT_FSIZE, &saved);
  rlimit small = saved;
  small.rlim_cur = 2048;
  setrlimit(RLIMIT_FSIZE, &small);
  const RunResult full = run({"import", evemu_events, "--desc", evemu_desc, "-o", dir + "/x.fpen"});
  setrlimit(RLIMIT_FSIZE, &saved);
  expect_one_line_error(full, "File too large", 1);
  assert_int_equal(furrow_test::dir_entries(dir).size(), 0);
  // The picture is not written when its SVG cannot be.
  expect_one_line_error(run({"hatch", "--model", "builtin:sphere", "--size", "160x100", "--count", "3", "-o",
                             dir + "/out.png", "--svg", "/proc/x.svg"}),
                        "/proc/x.svg", 1);
  assert_int_equal(furrow_test::dir_entries(dir).size(), 0);
  // The output of a recording is checked before recording starts.
  const RunResult rec = run({"record", "--input", source + "/data/demo.fpen", "-o", dir}, 10);
  expect_one_line_error(rec, "is a folder", 1);
  assert_int_equal(furrow_test::dir_entries(dir).size(), 0);
  // A temporary left by a killed process is removed by the next write of that output.
  const std::string out = dir + "/out.fvol";
  const std::string stale = out + ".tmp-Ab12Cd";
  furrow_test::write_text(stale, std::string(4096, 'x'));
  const timespec old[2] = {{time(nullptr) - 120, 0}, {time(nullptr) - 120, 0}};
  utimensat(AT_FDCWD, stale.c_str(), old, 0);
  assert_int_equal(run({"volume", "from-function", "sphere", "--res", "16", "-o", out}).status, 0);
  assert_int_equal(temporaries_of(dir, "out.fvol"), 0);
  assert_int_equal(furrow_test::dir_entries(dir).size(), 1);
}

// 3. SIGTERM while a large output is being written: the temporary goes, nothing is published.
void a_signal_leaves_no_temporary(void**) {
  const std::string dir = g_dir + "/signal";
  mkdir(dir.c_str(), 0755);
  const std::string out = dir + "/big.fvol";
  const pid_t child = fork();
  assert_true(child >= 0);
  if (child == 0) {
    execl(furrow_test::furrow_binary.c_str(), "furrow", "volume", "from-function", "seashell", "--res", "300", "-o",
          out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // The temporary appears once the grid is computed and is written for a while (86 MB).
  bool seen = false;
  int status = 0;
  for (int waited_ms = 0; waited_ms < 120'000 && !seen; ++waited_ms) {
    if (waitpid(child, &status, WNOHANG) == child) break;
    seen = temporaries_of(dir, "big.fvol") > 0;
    if (!seen) usleep(1000);
  }
  assert_true(seen);
  kill(child, SIGTERM);
  assert_int_equal(waitpid(child, &status, 0), child);
  assert_false(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  assert_int_equal(temporaries_of(dir, "big.fvol"), 0);
  assert_int_equal(furrow_test::dir_entries(dir).size(), 0);
}

// 4 and 5. Files named by options go through the same checked reader; a FIFO is refused at once.
void inputs_that_are_not_files_are_refused_at_once(void**) {
  expect_one_line_error(run({"decode", evemu_events, "--desc", "/dev/zero"}, 20), "/dev/zero: not a regular file", 1);
  expect_one_line_error(run({"import", evemu_events, "--desc", "/dev/zero", "-o", g_dir + "/z.fpen"}, 20),
                        "/dev/zero: not a regular file", 1);
  const std::string fifo = g_dir + "/in-fifo";
  assert_int_equal(mkfifo(fifo.c_str(), 0600), 0);
  expect_one_line_error(run({"decode", fifo}, 20), "not a regular file", 1);
  expect_one_line_error(run({"motif", "check", fifo}, 20), "not a regular file", 1);
  expect_one_line_error(run({"render", "--model", fifo, "--size", "160x100", "-o", g_dir + "/f.png"}, 20),
                        "not a regular file", 1);
  expect_one_line_error(run({"render", "--model", "builtin:sphere", "--replay", fifo, "--size", "160x100", "-o",
                             g_dir + "/f.png"}, 20),
                        "not a regular file", 1);
  unlink(fifo.c_str());
}

// 6. A long recording is decoded as it is read: the child's peak memory stays far below the
// file's size (reading it whole took about three times the file).
void a_long_recording_decodes_in_little_memory(void**) {
  const std::string path = g_dir + "/long.fpen";
  std::string text = furrow_test::read_file(source + "/data/demo.fpen");
  text.resize(text.find("\nsamples\n") + 9);
  text.reserve(size_t(40) << 20);
  for (int i = 0; i < 1'000'000; ++i)
    text += std::to_string(int64_t(i) * 2000) + " " + std::to_string(20000 + i % 5000) + " 14000 " +
            std::to_string(i % 600 < 300 ? 4000 : 0) + " 0 0 p " + (i % 600 < 300 ? "rd" : "r") + "\n";
  furrow_test::write_text(path, text);
  const size_t file_mb = text.size() >> 20;
  std::string().swap(text);  // the child's peak counts from this process's size at fork
  const pid_t child = fork();
  assert_true(child >= 0);
  if (child == 0) {
    if (!freopen("/dev/null", "w", stdout)) _exit(126);
    execl(furrow_test::furrow_binary.c_str(), "furrow", "decode", path.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  assert_int_equal(wait4(child, &status, 0, &usage), child);
  assert_true(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const long peak_mb = usage.ru_maxrss / 1024;
  print_message("decode of %zu MB: peak %ld MB\n", file_mb, peak_mb);
  if (!furrow_test::under_address_sanitizer) assert_true(peak_mb < 24);
  unlink(path.c_str());
}

// 7. A recording's long pause is not waited for headless.
void a_long_pause_is_skipped_headless(void**) {
  std::string text = furrow_test::read_file(source + "/data/demo.fpen");
  text = text.substr(0, text.find("samples\n") + 8);
  text += "0 1000 1000 4000 0 0 p rd\n1000000000000000 2000 2000 4000 0 0 p rd\n9223372036854775000 3000 3000 4000 0 0 p rd\n";
  const std::string gap = g_dir + "/gap.fpen";
  furrow_test::write_text(gap, text);
  const RunResult r = run({"kiosk", "--model", "builtin:sphere", "--size", "160x100", "--replay", gap, "--exit-when-done",
                           "--snapshot", g_dir + "/gap.png"}, 30);
  assert_int_equal(r.status, 0);
}

// 8. A malformed device spec is refused, not retried for ever.
void malformed_pen_specs_are_refused(void**) {
  for (const char* spec : {"hidapi:zzzz:1", "libusb:12345:1", "evdev:", "auto:x"}) {
    expect_one_line_error(run({"kiosk", "--exit-when-done", "--pen", spec, "--snapshot", g_dir + "/p.png"}, 20), spec, 2);
    expect_one_line_error(run({"record", "--input", spec, "-o", g_dir + "/p.fpen"}, 20), spec, 2);
  }
  const std::string conf = g_dir + "/pen.conf";
  furrow_test::write_text(conf, "[pen]\ninput = hidapi:zz:zz\n");
  expect_one_line_error(run({"kiosk", "--exit-when-done", "--config", conf, "--snapshot", g_dir + "/p.png"}, 20),
                        conf + ": input: hidapi:zz:zz", 1);
}

// 9. Every malformed option value is a usage error: exit status 2.
void malformed_values_exit_2(void**) {
  const std::vector<std::string> hatch{"hatch", "--model", "builtin:sphere", "--size", "160x100", "-o", g_dir + "/u.png"};
  const std::vector<std::vector<std::string>> extras = {
      {"--motif-size", "0"}, {"--motif-size", "x"}, {"--tone", "loud"}, {"--color", "12345"}, {"--width", "3"},
      {"--width", "0,2"},    {"--rotation", "x"},   {"--dash", "-1"},   {"--count", "0"},     {"--order", "99"},
      {"--size", "1x1"},     {"--view", "0,95"},    {"--reference", "up"}};
  for (const auto& extra : extras) {
    std::vector<std::string> args = hatch;
    args.insert(args.end(), extra.begin(), extra.end());
    expect_one_line_error(run(args), extra[0], 2);
  }
  const std::vector<std::string> kiosk{"kiosk", "--model", "builtin:sphere", "--size", "160x100", "--exit-when-done",
                                       "--snapshot", g_dir + "/u.png"};
  const std::vector<std::vector<std::string>> kiosk_extras = {
      {"--hatch", "gosper", "--hatch-count", "0"}, {"--hatch", "gosper", "--hatch-size", "0"},
      {"--hatch", "gosper", "--hatch-order", "-1"}, {"--rotate", "45"}, {"--area", "0,0,2"},
      {"--pressure-curve", "wobbly"}, {"--threads", "999"}, {"--windowed", "10x10"}};
  for (const auto& extra : kiosk_extras) {
    std::vector<std::string> args = kiosk;
    args.insert(args.end(), extra.begin(), extra.end());
    expect_one_line_error(run(args), extra[extra.size() - 2], 2);
  }
}

// 10. Messages say what was wrong: a folder given as --desc, a write's reason.
void messages_say_what_was_wrong(void**) {
  expect_one_line_error(run({"decode", evemu_events, "--desc", g_dir}), g_dir + ": is a directory, not a regular file", 1);
  expect_one_line_error(run({"kiosk", "--hatch", "dragon", "--hatch-order", "-1"}), "--hatch-order: Value -1 not in range 0 to 32", 2);
  // An axis whose range is empty is the input's fault, named at its line; nothing is written.
  std::string events = furrow_test::read_file(shared + "/evemu/UC-LOGIC_Tablet_WP5540U_Pen.events");
  const std::string x_axis = "\nA: 00 0 32767 ";
  assert_true(events.find(x_axis) != std::string::npos);
  events.replace(events.find(x_axis), x_axis.size(), "\nA: 00 40000 32767 ");
  const std::string bad = g_dir + "/empty-axis.events";
  furrow_test::write_text(bad, events);
  expect_one_line_error(run({"decode", bad}), bad + ":63: A: the axis's minimum is above its maximum", 1);
  expect_one_line_error(run({"import", bad, "-o", g_dir + "/empty-axis.fpen"}), bad + ":63: A:", 1);
  assert_int_equal(access((g_dir + "/empty-axis.fpen").c_str(), F_OK), -1);
}

// 11 to 14. The motif language: one reader; brackets, empty motifs and deep nesting mean one thing.
void motifs_mean_one_thing(void**) {
  const std::string poly = g_dir + "/stroke.motif";
  assert_int_equal(run({"motif", "from-recording", source + "/data/demo.fpen", "-o", poly}).status, 0);
  const RunResult check = run({"motif", "check", poly});
  assert_int_equal(check.status, 0);
  assert_true(contains(check.out, "polyline"));
  const std::string idle = g_dir + "/idle.txt";
  furrow_test::write_text(idle, "A -> B\nB -> A\naxiom: A\n");
  expect_one_line_error(run({"motif", "check", idle}), "draws nothing", 1);
  expect_one_line_error(run({"hatch", "--model", "builtin:sphere", "--size", "160x100", "--motif", idle, "-o",
                             g_dir + "/i.png"}),
                        "draws nothing", 1);
  std::string deep = "axiom: ";
  for (int i = 0; i < 70; ++i) deep += "F[";
  deep += "F";
  for (int i = 0; i < 70; ++i) deep += "]";
  furrow_test::write_text(g_dir + "/deep.txt", deep + "\n");
  expect_one_line_error(run({"motif", "check", g_dir + "/deep.txt"}), "70 deep", 1);
  // A bracketed motif repeated reaches as far as the same motif without brackets: the lowest
  // y any path reaches (the line walks up the sphere, over the top and round again).
  const auto reach = [&](const std::string& axiom) {
    const std::string m = g_dir + "/reach.txt";
    furrow_test::write_text(m, "axiom: " + axiom + "\n");
    const std::string svg = g_dir + "/reach.svg";
    assert_int_equal(run({"hatch", "--model", "builtin:sphere", "--size", "480x300", "--count", "1", "--motif-size", "0.9",
                          "--motif", m, "-o", g_dir + "/reach.png", "--svg", svg})
                         .status,
                     0);
    const std::string text = furrow_test::read_file(svg);
    size_t last = text.rfind("<path");
    assert_true(last != std::string::npos);
    const size_t end = text.find("\"/>", last);
    const size_t space = text.rfind(' ', end);
    return std::stod(text.substr(space + 1, end - space - 1));
  };
  const double plain = reach("FF"), bracketed = reach("[FF]");
  assert_true(std::abs(plain - bracketed) < 2.0);
  const double straight = reach("FFF"), nested = reach("F[F[F]]");
  assert_true(std::abs(straight - nested) < 2.0);
}

}  // namespace

int main() {
  g_dir = furrow_test::make_temp_dir("cli-files");
  if (g_dir.empty()) return 1;
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(an_output_is_never_an_input),
      cmocka_unit_test(devices_and_fifos_are_never_replaced),
      cmocka_unit_test(errors_leave_nothing_behind),
      cmocka_unit_test(a_signal_leaves_no_temporary),
      cmocka_unit_test(inputs_that_are_not_files_are_refused_at_once),
      cmocka_unit_test(a_long_recording_decodes_in_little_memory),
      cmocka_unit_test(a_long_pause_is_skipped_headless),
      cmocka_unit_test(malformed_pen_specs_are_refused),
      cmocka_unit_test(malformed_values_exit_2),
      cmocka_unit_test(messages_say_what_was_wrong),
      cmocka_unit_test(motifs_mean_one_thing),
  };
  const int failed = cmocka_run_group_tests(tests, nullptr, nullptr);
  furrow_test::remove_tree(g_dir);
  return failed;
}
