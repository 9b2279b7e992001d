// The visitors' gallery, driven through `furrow kiosk` headless on a recording of three visitors
// with pauses longer than the idle timeout between them: each idle reset saves a session folder
// (the picture the same PNG as a kiosk that only drew that visitor, the SVG one path per visible
// stroke piece grouped by colour, the input replaying to the same picture), --record-sessions
// writes each visitor's input, the journal restarts empty, the quota drops the oldest, an
// unwritable gallery costs a log line and the kiosk goes on; `furrow gallery list`, `export` and
// `contact-sheet` on the gallery made, and their bad inputs.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "hal/replay/replay.hpp"
#include "host/kiosk/journal.hpp"
#include "host/png.hpp"
#include "tests/support/files.hpp"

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
using furrow_test::RunResult;

constexpr int64_t second = 1'000'000;
const std::vector<std::string> scene{"--model", "builtin:sphere", "--size", "320x240"};

std::string in_group(const std::string& name) { return furrow_test::group_dir() + "/" + name; }

// A recording of visitors, each one stroke of `samples` + 1 samples across the sphere at the
// given tablet row, with the pen away `away_s` seconds after each (so the last visitor is reset too).
std::string write_visits(const std::string& name, const std::vector<int>& rows, int away_s, int samples = 40) {
  const std::string path = in_group(name);
  FILE* f = std::fopen(path.c_str(), "w");
  assert_non_null(f);
  std::fprintf(f, "furrow-pen 1\ndevice test pen\nx 0 1600 100\ny 0 1200 100\npressure 0 1023 0\n"
                  "tilt_x -64 63 1\ntilt_y -64 63 1\nsamples\n");
  int64_t t = 0;
  for (int y : rows) {
    std::fprintf(f, "%lld 600 %d 0 0 0 p r\n", (long long)t, y);
    for (int i = 0; i <= samples; ++i)
      std::fprintf(f, "%lld %d %d 700 0 0 p rd\n", (long long)(t += 5000), 600 + 400 * i / samples, y);
    std::fprintf(f, "%lld 1000 %d 0 0 0 p r\n", (long long)(t += 5000), y);
    std::fprintf(f, "%lld 0 0 0 0 0 - -\n", (long long)(t += 5000));
    t += int64_t(away_s) * second;
  }
  std::fprintf(f, "%lld 0 0 0 0 0 - -\n", (long long)t);
  std::fclose(f);
  return path;
}

std::string write_config(const std::string& name, const std::string& kiosk_keys) {
  const std::string path = in_group(name);
  furrow_test::write_text(path, "[kiosk]\nidle-timeout = 3\n" + kiosk_keys);
  return path;
}

RunResult kiosk(std::vector<std::string> args) {
  std::vector<std::string> a{"kiosk", "--exit-when-done"};
  a.insert(a.end(), scene.begin(), scene.end());
  a.insert(a.end(), args.begin(), args.end());
  const RunResult r = furrow_test::run_furrow(a);
  if (r.status != 0) fail_msg("kiosk: status %d: %s", r.status, r.err.c_str());
  return r;
}

// The PNG a kiosk that replays `recording` alone ends with.
std::string picture_of(const std::string& recording, const std::string& name) {
  const std::string png = in_group(name);
  kiosk({"--replay", recording, "--snapshot", png, "--gallery", "none"});
  return furrow_test::read_file(png);
}

std::vector<std::string> sessions_in(const std::string& gallery) {
  std::vector<std::string> names;
  for (const std::string& n : furrow_test::dir_entries(gallery))
    if (n[0] != '.') names.push_back(n);
  std::sort(names.begin(), names.end());  // oldest first
  return names;
}

int count_of(const std::string& text, const std::string& part) {
  int n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

const std::vector<int> rows{560, 680};

// The gallery the tests below look at: two visitors, each reset after 3 s without the pen.
const std::string& made_gallery() {
  static const std::string gallery = [] {
    const std::string g = in_group("gallery"), records = in_group("records"), journal = in_group("journal");
    const RunResult r = kiosk({"--replay", write_visits("visits.fpen", rows, 5), "--config", write_config("k.conf", ""),
                               "--gallery", g, "--record-sessions", records, "--journal", journal});
    if (!contains(r.err, "furrow: gallery: saved ")) fail_msg("no save logged: %s", r.err.c_str());
    return g;
  }();
  return gallery;
}

void each_reset_saves_a_whole_session(void**) {
  const std::vector<std::string> names = sessions_in(made_gallery());
  assert_int_equal(names.size(), 2);
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string dir = made_gallery() + "/" + names[i];
    const std::vector<std::string> files = furrow_test::dir_entries(dir);
    assert_int_equal(files.size(), 4);
    // The frame before the reset: the picture of a kiosk that drew only this visitor.
    const std::string alone = picture_of(write_visits("visitor" + std::to_string(i) + ".fpen", {rows[i]}, 0),
                                         "alone" + std::to_string(i) + ".png");
    const std::string saved = furrow_test::read_file(dir + "/picture.png");
    assert_true(saved.size() > 100);
    assert_true(saved == alone);
    // The visitor's input replays to the same picture.
    assert_true(picture_of(dir + "/input.fpen", "replayed" + std::to_string(i) + ".png") == saved);
    const std::string info = furrow_test::read_file(dir + "/session.txt");
    assert_true(contains(info, "strokes 1\n") && contains(info, "size 320x240\n"));
  }
  // Nothing temporary left beside them.
  assert_int_equal(furrow_test::dir_entries(made_gallery()).size(), 2);
}

// One stroke across the front of the sphere: one group (one colour), one path, in millimetres,
// with a width from the pen's pressure.
void the_svg_holds_one_path_per_visible_piece_grouped_by_colour(void**) {
  const std::string svg = furrow_test::read_file(made_gallery() + "/" + sessions_in(made_gallery())[0] + "/strokes.svg");
  assert_true(svg.rfind("<?xml", 0) == 0);
  assert_true(contains(svg, "<svg xmlns=\"http://www.w3.org/2000/svg\"") && contains(svg, "mm\" viewBox="));
  assert_int_equal(count_of(svg, "<g "), 1);
  assert_int_equal(count_of(svg, "</g>"), 1);
  assert_int_equal(count_of(svg, "<path d=\"M"), 1);
  assert_int_equal(count_of(svg, "/>"), 1);
  assert_int_equal(count_of(svg, "stroke-width=\""), 1);
  assert_true(contains(svg, "</svg>\n"));
  // Every opened element closed, in order: <svg <g <path/> </g> </svg>.
  const size_t g = svg.find("<g "), p = svg.find("<path"), ge = svg.find("</g>"), se = svg.find("</svg>");
  assert_true(svg.find("<svg") < g && g < p && p < ge && ge < se);
  const double width = std::stod(svg.substr(svg.find("stroke-width=\"") + 14));
  assert_true(width > 0.05 && width < 10);  // millimetres
}

void record_sessions_writes_each_visitors_input(void**) {
  made_gallery();
  const std::vector<std::string> records = furrow_test::files_with_suffix(in_group("records"), ".fpen");
  assert_int_equal(records.size(), 2);
  // The same samples as the gallery's (the names of one second sort differently with ".fpen").
  std::vector<std::string> recorded, saved;
  for (const std::string& r : records) recorded.push_back(furrow_test::read_file(r));
  for (const std::string& n : sessions_in(made_gallery()))
    saved.push_back(furrow_test::read_file(made_gallery() + "/" + n + "/input.fpen"));
  std::sort(recorded.begin(), recorded.end());
  std::sort(saved.begin(), saved.end());
  assert_true(recorded == saved);
  assert_true(recorded[0] != recorded[1]);
}

void the_journal_holds_no_strokes_after_a_reset(void**) {
  made_gallery();
  const furrow::host::JournalContents c = furrow::host::read_journal_text(furrow_test::read_file(in_group("journal")));
  assert_int_equal(int(c.verdict), int(furrow::host::JournalContents::Verdict::ok));
  assert_int_equal(c.scenes.size(), 1);
  assert_int_equal(c.actions.size(), 0);
  assert_true(c.tail_problem.empty());
}

// Keeping one session: the second visitor's stays, the first's went.
void the_quota_drops_the_oldest(void**) {
  const std::string g = in_group("quota");
  kiosk({"--replay", in_group("visits.fpen"), "--config", write_config("quota.conf", "gallery-keep-sessions = 1\n"),
         "--gallery", g});
  const std::vector<std::string> names = sessions_in(g);
  assert_int_equal(names.size(), 1);
  const std::vector<std::string> made = sessions_in(made_gallery());
  assert_true(furrow_test::read_file(g + "/" + names[0] + "/picture.png") ==
              furrow_test::read_file(made_gallery() + "/" + made[1] + "/picture.png"));
}

// At 1280x800 a session is about 630 KiB: two do not fit in one megabyte, the newest stays.
void the_megabyte_quota_drops_the_oldest(void**) {
  const std::string g = in_group("quota-mb");
  const RunResult r = furrow_test::run_furrow({"kiosk", "--exit-when-done", "--model", "builtin:sphere", "--size", "1280x800",
                                               "--replay", in_group("visits.fpen"), "--config",
                                               write_config("mb.conf", "gallery-max-mb = 1\n"), "--gallery", g});
  assert_int_equal(r.status, 0);
  assert_int_equal(count_of(r.err, "furrow: gallery: saved "), 2);
  const std::vector<std::string> names = sessions_in(g);
  assert_int_equal(names.size(), 1);
  assert_true(contains(r.err, "saved " + g + "/" + names[0] + " ("));
  assert_true(r.err.find("saved " + g + "/" + names[0] + " (") > r.err.find("furrow: gallery: saved "));
}

// A gallery under a regular file cannot be made, even by root: one line each reset, and the
// kiosk draws on to the end.
void an_unwritable_gallery_logs_and_the_kiosk_goes_on(void**) {
  furrow_test::write_text(in_group("plain-file"), "x");
  const RunResult r = kiosk({"--replay", in_group("visits.fpen"), "--config", in_group("k.conf"), "--gallery",
                             in_group("plain-file") + "/gallery", "--snapshot", in_group("unwritable.png")});
  assert_int_equal(count_of(r.err, "furrow: gallery: "), 2);
  assert_int_equal(count_of(r.err, "(the kiosk goes on)"), 2);
  // The visitor's input is spooled into the gallery's folder: that cannot be made either.
  assert_int_equal(count_of(r.err, "furrow: visit input: "), 2);
  assert_int_equal(count_of(r.err, "(this visitor's input is not kept; the kiosk goes on)\n"), 2);
  assert_true(contains(r.out, "hash: "));
}

// The kiosk with files limited to 16 KiB, as on a disk about to fill: the pictures (60 KB) cannot
// be written. A write past the limit fails as on a full disk (SIGXFSZ ignored, as a full disk
// sends none).
RunResult kiosk_with_file_limit(const std::vector<std::string>& args, rlim_t bytes) {
  const std::string dir = furrow_test::make_temp_dir("fsize");
  std::vector<std::string> words{furrow_test::furrow_binary, "kiosk", "--exit-when-done"};
  words.insert(words.end(), scene.begin(), scene.end());
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const rlimit limit{bytes, bytes};
    setrlimit(RLIMIT_FSIZE, &limit);
    std::signal(SIGXFSZ, SIG_IGN);
    setenv("SDL_VIDEODRIVER", "dummy", 1);
    dup2(open((dir + "/stdout").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), 1);
    dup2(open((dir + "/stderr").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), 2);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  assert_true(pid > 0 && waitpid(pid, &status, 0) == pid);
  RunResult r;
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = furrow_test::read_file(dir + "/stdout");
  r.err = furrow_test::read_file(dir + "/stderr");
  furrow_test::remove_tree(dir);
  rmdir(dir.c_str());
  return r;
}

// Each reset logs one line and leaves nothing behind; the kiosk plays the recording to its end
// (where its own snapshot cannot be written either: that is its one error, at exit).
void a_full_disk_logs_and_the_kiosk_goes_on(void**) {
  const std::string g = in_group("full");
  const RunResult r = kiosk_with_file_limit({"--replay", in_group("visits.fpen"), "--config", in_group("k.conf"),
                                             "--gallery", g, "--snapshot", in_group("full.png")},
                                            16 << 10);
  assert_int_equal(count_of(r.err, "furrow: gallery: "), 2);
  assert_int_equal(count_of(r.err, "(the kiosk goes on)"), 2);
  assert_int_equal(furrow_test::dir_entries(g).size(), 0);
  assert_int_equal(r.status, 1);
  const size_t last_line = r.err.rfind('\n', r.err.size() - 2);
  assert_true(contains(r.err.substr(last_line + 1), "full.png"));
}

// A disk that fills in the middle of a visit (files limited to 96 KiB: the 60 KB snapshot fits,
// the spool of a 4,000-sample stroke, about 150 KB, does not): one line, the drawing the same as
// a kiosk's that recorded nothing, and the samples before the failure kept in --record-sessions.
void a_disk_failing_mid_visit_logs_once_and_the_drawing_is_unaffected(void**) {
  const std::string visit = write_visits("long-visit.fpen", {620}, 0, 4000), records = in_group("records-full");
  const RunResult plain = kiosk({"--replay", visit, "--snapshot", in_group("long-plain.png"), "--gallery", "none"});
  const RunResult r = kiosk_with_file_limit(
      {"--replay", visit, "--gallery", "none", "--record-sessions", records, "--snapshot", in_group("long-full.png")}, 96 << 10);
  assert_int_equal(r.status, 0);
  assert_int_equal(count_of(r.err, "\n"), 1);
  assert_true(contains(r.err, "furrow: visit input: ") && contains(r.err, ": write failed after ") &&
              contains(r.err, "(the samples before it are kept; the kiosk goes on)\n"));
  const std::string hash = plain.out.substr(plain.out.find("hash: "));
  assert_true(hash.size() > 10);
  assert_true(contains(r.out, hash));
  const std::vector<std::string> kept = furrow_test::files_with_suffix(records, ".fpen");
  assert_int_equal(kept.size(), 1);
  furrow::hal::Recording back;
  std::string error;
  assert_true(furrow::hal::load_recording(kept[0], back, error));
  assert_true(back.samples.size() > 1000 && back.samples.size() < 4000);
  assert_int_equal(furrow_test::dir_entries(records).size(), 1);
}

// A kiosk that was killed left its visitor's spool in the gallery's folder: the next start keeps
// it in --record-sessions beside the two visitors of this run, and the gallery holds no trace of it.
void a_spool_left_by_a_killed_kiosk_is_kept_at_the_next_start(void**) {
  made_gallery();
  const std::string g = in_group("restarted"), records = in_group("records-restarted");
  mkdir(g.c_str(), 0700);
  furrow::hal::Recording left, back;
  std::string error;
  assert_true(furrow::hal::load_recording(in_group("visits.fpen"), left, error));
  furrow_test::write_text(g + "/.visit-input-1-1.fpen", furrow_test::read_file(in_group("visits.fpen")));
  const RunResult r = kiosk({"--replay", in_group("visits.fpen"), "--config", in_group("k.conf"), "--gallery", g,
                             "--record-sessions", records});
  assert_int_equal(count_of(r.err, "furrow: visit input: kept the input of a visit the kiosk did not close"), 1);
  const std::vector<std::string> kept = furrow_test::files_with_suffix(records, ".fpen");
  assert_int_equal(kept.size(), 3);
  int same = 0;
  for (const std::string& k : kept) same += furrow::hal::load_recording(k, back, error) && back.samples == left.samples;
  assert_int_equal(same, 1);
  assert_int_equal(sessions_in(g).size(), 2);
  assert_int_equal(furrow_test::dir_entries(g).size(), 2);
}

void gallery_list_and_export(void**) {
  const RunResult list = furrow_test::run_furrow({"gallery", "--gallery", made_gallery(), "list"});
  assert_int_equal(list.status, 0);
  assert_int_equal(count_of(list.out, "\n"), 2);
  assert_int_equal(count_of(list.out, " 1 strokes  320x240  "), 2);
  const std::string out = in_group("exported");
  const RunResult e = furrow_test::run_furrow({"gallery", "--gallery", made_gallery(), "export", out});
  assert_int_equal(e.status, 0);
  assert_true(contains(e.out, "exported 2 sessions"));
  for (const std::string& n : sessions_in(made_gallery()))
    assert_true(furrow_test::read_file(out + "/" + n + "/picture.png") ==
                furrow_test::read_file(made_gallery() + "/" + n + "/picture.png"));
  const RunResult none = furrow_test::run_furrow({"gallery", "--gallery", made_gallery(), "export", out, "--day", "2001-01-01"});
  assert_int_equal(none.status, 0);
  assert_true(contains(none.out, "exported 0 sessions"));
}

uint32_t big_endian(const std::string& s, size_t at) {
  return uint32_t(uint8_t(s[at])) << 24 | uint32_t(uint8_t(s[at + 1])) << 16 | uint32_t(uint8_t(s[at + 2])) << 8 |
         uint8_t(s[at + 3]);
}

// Two 320x240 pictures side by side with 8-pixel gaps.
void a_contact_sheet_of_the_days_pictures(void**) {
  const std::string sheet = in_group("sheet.png");
  const RunResult r = furrow_test::run_furrow({"gallery", "--gallery", made_gallery(), "contact-sheet", sheet});
  assert_int_equal(r.status, 0);
  const std::string png = furrow_test::read_file(sheet);
  assert_true(png.size() > 24 && png.compare(1, 3, "PNG") == 0);
  assert_int_equal(big_endian(png, 16), 2 * (320 + 8) + 8);
  assert_int_equal(big_endian(png, 20), 240 + 2 * 8);
  // Each thumbnail is its picture scaled down: the middle of the first is the picture's middle
  // (the sphere, averaged over a pixel), the gaps are the sheet's background.
  std::vector<uint32_t> px, first;
  int w = 0, h = 0, fw = 0, fh = 0;
  std::string error;
  assert_true(furrow::host::read_png(sheet, px, w, h, error));
  const std::vector<std::string> names = sessions_in(made_gallery());
  assert_true(furrow::host::read_png(made_gallery() + "/" + names[0] + "/picture.png", first, fw, fh, error));
  assert_true(fw == 320 && fh == 240);
  assert_int_equal(px[size_t(4) * w + 4], px[size_t(h - 4) * w + w - 4]);
  const uint32_t middle = px[size_t(8 + 120) * w + 8 + 160], picture_middle = first[size_t(120) * 320 + 160];
  assert_true(middle != px[4]);
  for (int shift : {0, 8, 16}) assert_int_equal((middle >> shift) & 0xff, (picture_middle >> shift) & 0xff);
  furrow_test::expect_one_line_error(
      furrow_test::run_furrow({"gallery", "--gallery", made_gallery(), "contact-sheet", sheet, "--day", "2001-01-01"}),
      "no sessions on 2001-01-01");
}

void bad_galleries_are_named(void**) {
  furrow_test::expect_one_line_error(furrow_test::run_furrow({"gallery", "--gallery", in_group("missing"), "list"}),
                                     in_group("missing"));
  const std::string g = in_group("corrupt");
  mkdir(g.c_str(), 0755);
  mkdir((g + "/2020-01-01_000000").c_str(), 0755);
  furrow_test::write_text(g + "/2020-01-01_000000/session.txt", "furrow-session 1\nwhen x\n");
  furrow_test::expect_one_line_error(furrow_test::run_furrow({"gallery", "--gallery", g, "list"}), "2020-01-01_000000");
  furrow_test::expect_one_line_error(furrow_test::run_furrow({"gallery", "--gallery", made_gallery(), "list", "--day", "tuesday"}),
                                     "--day", 2);
  // A --record-sessions folder that cannot be made is refused before anything opens.
  furrow_test::write_text(in_group("not-a-folder"), "x");
  furrow_test::expect_one_line_error(
      furrow_test::run_furrow({"kiosk", "--exit-when-done", "--record-sessions", in_group("not-a-folder") + "/records"}),
      "--record-sessions: ");
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(each_reset_saves_a_whole_session),
      cmocka_unit_test(the_svg_holds_one_path_per_visible_piece_grouped_by_colour),
      cmocka_unit_test(record_sessions_writes_each_visitors_input),
      cmocka_unit_test(the_journal_holds_no_strokes_after_a_reset),
      cmocka_unit_test(the_quota_drops_the_oldest),
      cmocka_unit_test(the_megabyte_quota_drops_the_oldest),
      cmocka_unit_test(an_unwritable_gallery_logs_and_the_kiosk_goes_on),
      cmocka_unit_test(a_full_disk_logs_and_the_kiosk_goes_on),
      cmocka_unit_test(a_disk_failing_mid_visit_logs_once_and_the_drawing_is_unaffected),
      cmocka_unit_test(a_spool_left_by_a_killed_kiosk_is_kept_at_the_next_start),
      cmocka_unit_test(gallery_list_and_export),
      cmocka_unit_test(a_contact_sheet_of_the_days_pictures),
      cmocka_unit_test(bad_galleries_are_named),
  };
  return cmocka_run_group_tests(tests, furrow_test::make_group_dir, furrow_test::remove_group_dir);
}
