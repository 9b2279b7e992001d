// The kiosk's journal in the process: the demo's strokes written and replayed give the same
// framebuffer hash as drawing them; a journal cut at any byte or with any byte of a record
// flipped keeps exactly the whole records before the damage (and the file is cut there); an
// empty one starts anew; another version, another scene or a file that is no journal is set
// aside untouched, never trusted; a journal compacted at an idle reset holds only what came after.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "host/kiosk/journal.hpp"
#include "tests/support/demo_strokes.hpp"
#include "tests/support/files.hpp"

// cmocka last: its fail() macro clashes with the standard library.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

using namespace furrow;
using namespace furrow::host;

namespace {

using furrow_test::demo_drawn;
using furrow_test::fresh_session;
using furrow_test::hash_of;
using furrow_test::model_spec;
using furrow_test::scene_of;

std::string journal_text(size_t strokes) {
  std::string t = journal_header() + encode_scene(scene_of(*fresh_session()));
  for (size_t i = 0; i < strokes; ++i) t += encode_stroke(demo_drawn().strokes[i]);
  return t;
}

std::string path_in_group(const char* name) { return furrow_test::group_dir() + "/" + name; }

void write_bytes(const std::string& path, const std::string& bytes) {
  FILE* f = std::fopen(path.c_str(), "wb");
  assert_non_null(f);
  assert_int_equal(std::fwrite(bytes.data(), 1, bytes.size(), f), bytes.size());
  std::fclose(f);
}

// Opens the journal at `path`, replays it on a fresh canvas and returns the hash.
uint64_t restored_hash(const std::string& path, size_t* actions = nullptr) {
  std::unique_ptr<Session> s = fresh_session();
  std::string error;
  std::unique_ptr<Journal> j = Journal::open(path, scene_of(*s), error);
  if (!j) fail_msg("%s", error.c_str());
  const size_t n = j->replay(s->canvas());
  if (actions) *actions = n;
  return hash_of(*s);
}

void the_demo_has_many_strokes(void**) {
  const furrow_test::DemoDrawn& d = demo_drawn();
  assert_true(d.strokes.size() >= 10);
  assert_int_equal(d.hashes.size(), d.strokes.size() + 1);
  assert_true(d.hashes.front() != d.hashes.back());
}

void appended_strokes_replay_to_the_same_hash(void**) {
  const std::string path = path_in_group("appended");
  const furrow_test::DemoDrawn& d = demo_drawn();
  {
    std::unique_ptr<Session> s = fresh_session();
    std::string error;
    std::unique_ptr<Journal> j = Journal::open(path, scene_of(*s), error);
    if (!j) fail_msg("%s", error.c_str());
    assert_int_equal(j->actions_read(), 0);
    for (const Stroke& c : d.strokes) j->append_stroke(c);
    j->flush();
    const JournalStats st = j->stats();
    assert_int_equal(st.records, d.strokes.size());
    assert_int_equal(st.durable, d.strokes.size());
    assert_true(st.syncs >= 1);
  }
  size_t actions = 0;
  assert_int_equal(restored_hash(path, &actions), d.hashes.back());
  assert_int_equal(actions, d.strokes.size());
  // Opened again without new strokes: the same picture (nothing was appended by reading).
  assert_int_equal(restored_hash(path), d.hashes.back());
}

// Compaction at an idle reset: the journal holds its scene only, appending goes on in the new
// file, and no temporary is left beside it.
void a_restarted_journal_holds_only_what_came_after(void**) {
  const std::string path = path_in_group("restarted");
  const furrow_test::DemoDrawn& d = demo_drawn();
  {
    std::unique_ptr<Session> s = fresh_session();
    std::string error;
    std::unique_ptr<Journal> j = Journal::open(path, scene_of(*s), error);
    if (!j) fail_msg("%s", error.c_str());
    for (size_t i = 0; i < 3; ++i) j->append_stroke(d.strokes[i]);
    assert_true(j->restart());
    assert_int_equal(j->actions(), 0);
    assert_true(furrow_test::read_file(path) == journal_header() + encode_scene(scene_of(*s)));
    j->append_stroke(d.strokes[0]);
    j->flush();
  }
  size_t actions = 0;
  assert_int_equal(restored_hash(path, &actions), d.hashes[1]);
  assert_int_equal(actions, 1);
  for (const std::string& name : furrow_test::dir_entries(furrow_test::group_dir()))
    assert_true(name.rfind("restarted.tmp", 0) != 0);
}

void a_clear_is_replayed(void**) {
  const std::string path = path_in_group("cleared");
  const furrow_test::DemoDrawn& d = demo_drawn();
  std::string t = journal_text(3) + encode_clear() + encode_stroke(d.strokes[0]);
  write_bytes(path, t);
  size_t actions = 0;
  // After the clear only the first stroke remains.
  assert_int_equal(restored_hash(path, &actions), d.hashes[1]);
  assert_int_equal(actions, 5);
}

// Every cut of the file: the whole records before it are kept, the file is cut to them.
void a_journal_cut_anywhere_keeps_its_whole_records(void**) {
  const size_t strokes = 4;
  const std::string whole = journal_text(strokes);
  std::vector<size_t> ends;  // where each whole-journal prefix of k strokes ends
  for (size_t k = 0; k <= strokes; ++k) ends.push_back(journal_text(k).size());
  const std::string path = path_in_group("cut");
  for (size_t cut = ends[0]; cut < whole.size(); ++cut) {
    const JournalContents c = read_journal_text(whole.substr(0, cut));
    size_t k = 0;
    while (k + 1 <= strokes && ends[k + 1] <= cut) ++k;
    assert_int_equal(c.verdict, JournalContents::Verdict::ok);
    assert_int_equal(c.actions.size(), k);
    assert_int_equal(c.good_bytes, ends[k]);
    assert_true(cut == ends[k] ? c.tail_problem.empty() : !c.tail_problem.empty());
  }
  // Through open(): the damaged file is cut back to its whole records, and the picture is theirs.
  const size_t cut = ends[2] + 7;
  write_bytes(path, whole.substr(0, cut));
  assert_int_equal(restored_hash(path), demo_drawn().hashes[2]);
  assert_int_equal(furrow_test::read_file(path).size(), ends[2]);
}

void a_flipped_bit_is_found_and_cut(void**) {
  const std::string whole = journal_text(4);
  const size_t from = journal_text(2).size(), to = journal_text(3).size();
  for (size_t at = from; at < to; ++at) {
    for (int bit = 0; bit < 8; bit += 3) {
      std::string damaged = whole;
      damaged[at] = char(damaged[at] ^ (1 << bit));
      const JournalContents c = read_journal_text(damaged);
      assert_int_equal(c.actions.size(), 2);
      assert_int_equal(c.good_bytes, from);
      assert_false(c.tail_problem.empty());
    }
  }
  const std::string path = path_in_group("flipped");
  std::string damaged = whole;
  damaged[from + 20] = char(damaged[from + 20] ^ 0x10);
  write_bytes(path, damaged);
  assert_int_equal(restored_hash(path), demo_drawn().hashes[2]);
}

void an_empty_journal_starts_anew(void**) {
  for (size_t length : {size_t(0), size_t(5)}) {  // empty, and a header cut short
    const std::string path = path_in_group("empty");
    write_bytes(path, journal_header().substr(0, length));
    size_t actions = 99;
    assert_int_equal(restored_hash(path, &actions), demo_drawn().hashes[0]);
    assert_int_equal(actions, 0);
    assert_true(furrow_test::read_file(path) == journal_text(0));
  }
}

// The journal is renamed aside with its bytes, and a new one made.
void expect_set_aside(const std::string& name, const std::string& bytes) {
  const std::string dir = furrow_test::group_dir() + "/" + name;
  mkdir(dir.c_str(), 0700);
  const std::string path = dir + "/journal";
  write_bytes(path, bytes);
  size_t actions = 99;
  assert_int_equal(restored_hash(path, &actions), demo_drawn().hashes[0]);
  assert_int_equal(actions, 0);
  const std::vector<std::string> entries = furrow_test::dir_entries(dir);
  assert_int_equal(entries.size(), 2);
  const std::string aside = dir + "/" + (entries[0] == "journal" ? entries[1] : entries[0]);
  assert_true(aside.find("/journal.old-") != std::string::npos);
  assert_true(furrow_test::read_file(aside) == bytes);
  assert_true(furrow_test::read_file(path) == journal_text(0));
}

void other_versions_scenes_and_files_are_set_aside(void**) {
  std::string other_version = journal_text(2);
  other_version[8] = char(journal_version + 1);
  expect_set_aside("version", other_version);
  expect_set_aside("not-a-journal", "\x89PNG\r\n\x1a\n and so on, not a journal at all");
  JournalScene other = scene_of(*fresh_session());
  other.size.width = 161;
  expect_set_aside("scene", journal_header() + encode_scene(other) + encode_stroke(demo_drawn().strokes[0]));
}

void malformed_records_with_good_crcs_are_cut(void**) {
  // Records with sound CRCs: a stroke one byte short of its points, and one of an unknown type.
  const std::string whole = encode_stroke(demo_drawn().strokes[0]);
  const std::string short_stroke = encode_record(whole[8], whole.substr(9, whole.size() - 10));
  const std::string base = journal_text(1);
  for (const std::string& bad : {short_stroke, encode_record(0x63, "")}) {
    const JournalContents c = read_journal_text(base + bad + encode_stroke(demo_drawn().strokes[1]));
    assert_int_equal(c.actions.size(), 1);
    assert_int_equal(c.good_bytes, base.size());
    assert_false(c.tail_problem.empty());
  }
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(the_demo_has_many_strokes),
      cmocka_unit_test(appended_strokes_replay_to_the_same_hash),
      cmocka_unit_test(a_restarted_journal_holds_only_what_came_after),
      cmocka_unit_test(a_clear_is_replayed),
      cmocka_unit_test(a_journal_cut_anywhere_keeps_its_whole_records),
      cmocka_unit_test(a_flipped_bit_is_found_and_cut),
      cmocka_unit_test(an_empty_journal_starts_anew),
      cmocka_unit_test(other_versions_scenes_and_files_are_set_aside),
      cmocka_unit_test(malformed_records_with_good_crcs_are_cut),
  };
  return cmocka_run_group_tests(tests, furrow_test::make_group_dir, furrow_test::remove_group_dir);
}
