// The visitor's input spooled to disk as it arrives (host/kiosk/visit_archive.hpp), driven by the
// bundled demo recording's samples: a visit of 400,000 samples keeps the heap flat and leaves a
// spool of exactly the cap that parses back to the samples given; an unwritable folder costs one
// line a visit (and the next folder is used when there is one); samples before the first one in
// proximity are not kept; a spool a killed kiosk left is kept in --record-sessions (cut at a
// half-written line) or removed, and one still being written is left alone.
#include <fcntl.h>
#include <malloc.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "hal/replay/replay.hpp"
#include "host/kiosk/visit_archive.hpp"
#include "tests/support/files.hpp"
#include "tests/support/sanitizer.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

namespace {

using furrow::hal::PenSample;
using furrow::host::VisitRecorder;

const furrow::hal::Recording& demo() {
  static const furrow::hal::Recording r = [] {
    furrow::hal::Recording out;
    std::string error;
    if (!furrow::hal::load_recording(FURROW_SOURCE_DIR "/data/demo.fpen", out, error)) fail_msg("%s", error.c_str());
    return out;
  }();
  return r;
}

// The demo's samples played over and over, each round later than the last: sample `i` of a visit.
PenSample visit_sample(size_t i) {
  const std::vector<PenSample>& s = demo().samples;
  PenSample p = s[i % s.size()];
  p.t_us += int64_t(i / s.size()) * (s.back().t_us + 5000);
  return p;
}

// What `run` wrote to standard error.
std::string stderr_of(const std::function<void()>& run) {
  const std::string path = furrow_test::group_dir() + "/stderr";
  std::fflush(stderr);
  const int saved = dup(STDERR_FILENO), fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  dup2(fd, STDERR_FILENO);
  close(fd);
  run();
  std::fflush(stderr);
  dup2(saved, STDERR_FILENO);
  close(saved);
  return furrow_test::read_file(path);
}

int lines_of(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string fresh_dir(const std::string& name) {
  const std::string dir = furrow_test::group_dir() + "/" + name;
  assert_int_equal(mkdir(dir.c_str(), 0755), 0);
  return dir;
}

void feed(VisitRecorder& r, size_t from, size_t to) {
  for (size_t i = from; i < to; ++i) r.sample(demo().info, visit_sample(i));
}

void a_long_visit_is_capped_on_disk_and_the_heap_stays_flat(void**) {
  const std::string dir = fresh_dir("long");
  VisitRecorder r({dir});
  size_t heap_early = 0, heap_late = 0;
  const std::string err = stderr_of([&] {
    feed(r, 0, 1000);
    heap_early = mallinfo2().uordblks;
    feed(r, 1000, 400'000);
    heap_late = mallinfo2().uordblks;
  });
  assert_true(r.recording());
  // Held in memory, the 399,000 samples after the first thousand were 15 MB.
  if (!furrow_test::under_address_sanitizer) assert_true(heap_late < heap_early + 4096);
  assert_int_equal(lines_of(err), 1);
  assert_true(contains(err, "furrow: visit input: visit longer than 360000 samples: the rest is not recorded\n"));

  const std::string spool = r.take();
  assert_false(r.recording());
  assert_true(spool.rfind(dir + "/" + furrow::host::visit_spool_prefix, 0) == 0);
  assert_int_equal(furrow_test::dir_entries(dir).size(), 1);  // the closed spool, no temporary
  furrow::hal::RecordingReader reader;
  std::string error;
  assert_true(reader.open(spool, error));
  assert_true(reader.info() == demo().info);
  PenSample s{};
  size_t n = 0;
  for (; reader.next(s); ++n)
    if (s != visit_sample(n)) fail_msg("sample %zu differs", n);
  assert_true(reader.error().empty());
  assert_int_equal(n, furrow::host::max_visit_samples);
  struct stat st {};
  assert_int_equal(stat(spool.c_str(), &st), 0);
  std::printf("spool of %zu samples: %lld bytes (%.1f a sample); heap %zu -> %zu bytes\n", n, (long long)st.st_size,
              double(st.st_size) / double(n), heap_early, heap_late);
}

// The first sample kept is the first in proximity; with no folder nothing is kept at all.
void a_visit_starts_at_the_first_sample_in_proximity(void**) {
  const std::string dir = fresh_dir("start");
  VisitRecorder r({dir});
  PenSample away = visit_sample(0);
  away.in_proximity = away.tip_down = false;
  r.sample(demo().info, away);
  assert_false(r.recording());
  assert_int_equal(furrow_test::dir_entries(dir).size(), 0);
  assert_string_equal(r.take().c_str(), "");
  feed(r, 0, 10);
  const std::string spool = r.take();
  furrow::hal::PenDeviceInfo info;
  uint64_t samples = 0;
  std::string error;
  assert_true(furrow::hal::validate_recording_file(spool, info, samples, error));
  assert_int_equal(samples, 10);

  VisitRecorder none({});
  feed(none, 0, 10);
  assert_false(none.recording());
  assert_string_equal(none.take().c_str(), "");
}

// A folder under a regular file cannot be made, even by root: one line each visit, no spool, and
// the recorder takes samples on; a second folder takes the spool without a word.
void an_unwritable_spool_folder_costs_one_line_a_visit(void**) {
  const std::string plain = furrow_test::group_dir() + "/plain-file";
  furrow_test::write_text(plain, "x");
  VisitRecorder r({plain + "/gallery"});
  const std::string err = stderr_of([&] {
    for (int visit = 0; visit < 2; ++visit) {
      feed(r, 0, 500);
      assert_false(r.recording());
      assert_string_equal(r.take().c_str(), "");
    }
  });
  assert_int_equal(lines_of(err), 2);
  assert_true(contains(err, "furrow: visit input: " + plain + ": not a folder"));
  assert_true(contains(err, "(this visitor's input is not kept; the kiosk goes on)\n"));

  const std::string good = fresh_dir("fallback");
  VisitRecorder second({plain + "/gallery", good});
  std::string spool;
  assert_int_equal(stderr_of([&] {
                     feed(second, 0, 500);
                     spool = second.take();
                   }).size(),
                   0);
  assert_true(spool.rfind(good + "/", 0) == 0);
}

// A kiosk killed in the middle of a visit: its spool is the temporary a RecordingWriter writes.
std::string spool_left_by_a_killed_kiosk(const std::string& dir, size_t samples) {
  const pid_t pid = fork();
  if (pid == 0) {
    VisitRecorder r({dir});
    feed(r, 0, samples);
    _exit(0);  // no destructor closes it
  }
  int status = 0;
  assert_true(pid > 0 && waitpid(pid, &status, 0) == pid && WIFEXITED(status));
  const std::vector<std::string> left = furrow_test::dir_entries(dir);
  assert_int_equal(left.size(), 1);
  assert_true(contains(left[0], ".partial"));
  return dir + "/" + left[0];
}

void a_spool_a_crash_left_is_kept_in_record_sessions_or_removed(void**) {
  const std::string gallery = fresh_dir("crashed-gallery"), records = fresh_dir("crashed-records");
  // A power cut in the middle of a line: the line is cut off, the samples before it are kept.
  const std::string spool = spool_left_by_a_killed_kiosk(gallery, 300);
  const int fd = open(spool.c_str(), O_WRONLY | O_APPEND);
  assert_true(fd >= 0 && write(fd, "123456 7", 8) == 8);
  close(fd);
  const std::string kept_err = stderr_of([&] { furrow::host::recover_visit_spools({gallery}, records); });
  assert_int_equal(lines_of(kept_err), 1);
  assert_true(contains(kept_err, "furrow: visit input: kept the input of a visit the kiosk did not close"));
  assert_true(contains(kept_err, "(300 samples; cut at "));
  assert_int_equal(furrow_test::dir_entries(gallery).size(), 0);
  const std::vector<std::string> kept = furrow_test::files_with_suffix(records, ".fpen");
  assert_int_equal(kept.size(), 1);
  furrow::hal::Recording back;
  std::string error;
  assert_true(furrow::hal::load_recording(kept[0], back, error));
  assert_int_equal(back.samples.size(), 300);
  assert_true(back.samples[299] == visit_sample(299));

  // Without a --record-sessions folder it is removed, with one line.
  spool_left_by_a_killed_kiosk(gallery, 50);
  const std::string removed_err = stderr_of([&] { furrow::host::recover_visit_spools({gallery}, ""); });
  assert_int_equal(lines_of(removed_err), 1);
  assert_true(contains(removed_err, "furrow: visit input: removed the input of a visit the kiosk did not close"));
  assert_int_equal(furrow_test::dir_entries(gallery).size(), 0);

  // A spool still being written (its writer holds its lock) is not touched.
  VisitRecorder live({gallery});
  feed(live, 0, 20);
  assert_int_equal(stderr_of([&] { furrow::host::recover_visit_spools({gallery}, records); }).size(), 0);
  assert_int_equal(furrow_test::dir_entries(gallery).size(), 1);
  assert_true(live.recording());
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(a_long_visit_is_capped_on_disk_and_the_heap_stays_flat),
      cmocka_unit_test(a_visit_starts_at_the_first_sample_in_proximity),
      cmocka_unit_test(an_unwritable_spool_folder_costs_one_line_a_visit),
      cmocka_unit_test(a_spool_a_crash_left_is_kept_in_record_sessions_or_removed),
  };
  return cmocka_run_group_tests(tests, furrow_test::make_group_dir, furrow_test::remove_group_dir);
}
