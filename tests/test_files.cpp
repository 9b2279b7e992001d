// files/: whole-file reads with a limit (regular files only, FIFOs refused without waiting for a
// writer) and the atomic writer (nothing half-written, nothing left behind on failure).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <string>
#include <vector>

#include "files/files.hpp"
#include "test_files.hpp"

extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
}

using namespace furrow;

namespace {

std::string g_dir;

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

void reads_whole_regular_files(void**) {
  const std::string path = g_dir + "/a.txt";
  furrow_test::write_text(path, "hello, file");
  std::string text, error;
  assert_true(files::read_file(path, 11, text, error));
  assert_string_equal(text.c_str(), "hello, file");
  std::vector<uint8_t> bytes;
  assert_true(files::read_file(path, 100, bytes, error));
  assert_int_equal(bytes.size(), 11);
  // One byte over the limit is refused with both sizes.
  assert_false(files::read_file(path, 10, text, error));
  assert_string_equal(error.c_str(), (path + ": too large (11 bytes, at most 10)").c_str());
  assert_true(text.empty());
  const std::string empty = g_dir + "/empty";
  furrow_test::write_text(empty, "");
  assert_true(files::read_file(empty, 0, text, error));
  assert_true(text.empty());
}

void refuses_what_is_not_a_regular_file(void**) {
  std::string text, error;
  assert_false(files::read_file(g_dir + "/missing", 100, text, error));
  assert_true(starts_with(error, g_dir + "/missing: cannot open: No such file"));
  assert_false(files::read_file(g_dir, 100, text, error));
  assert_string_equal(error.c_str(), (g_dir + ": is a directory, not a regular file").c_str());
  // A FIFO with no writer: refused at once instead of waiting for one.
  const std::string fifo = g_dir + "/fifo";
  assert_int_equal(mkfifo(fifo.c_str(), 0600), 0);
  assert_false(files::read_file(fifo, 100, text, error));
  assert_string_equal(error.c_str(), (fifo + ": not a regular file").c_str());
  assert_false(files::read_file("/dev/zero", 100, text, error));
  assert_string_equal(error.c_str(), "/dev/zero: not a regular file");
}

void atomic_file_replaces_only_on_commit(void**) {
  const std::string dir = g_dir + "/atomic";
  mkdir(dir.c_str(), 0755);
  const std::string path = dir + "/out.bin";
  furrow_test::write_text(path, "old contents");
  {
    files::AtomicFile f;
    std::string error;
    assert_true(f.open(path, error));
    assert_true(starts_with(f.temp_path(), path + ".tmp-"));
    assert_true(f.write("new"));
    // Until the commit the old file is what readers see.
    assert_string_equal(furrow_test::slurp(path).c_str(), "old contents");
    assert_int_equal(furrow_test::dir_entries(dir).size(), 2);
    assert_true(f.commit(error));
  }
  assert_string_equal(furrow_test::slurp(path).c_str(), "new");
  assert_int_equal(furrow_test::dir_entries(dir).size(), 1);  // no temporary left behind
  struct stat st {};
  assert_int_equal(stat(path.c_str(), &st), 0);
  assert_true((st.st_mode & 0044) != 0);  // readable by others, like any file the user writes
  {
    files::AtomicFile f;
    std::string error;
    assert_true(f.open(path, error, ".partial"));
    assert_true(f.temp_path().size() > 8 && f.temp_path().compare(f.temp_path().size() - 8, 8, ".partial") == 0);
    assert_true(f.write("abandoned"));
  }  // destroyed without a commit: the temporary is gone, the file untouched
  assert_string_equal(furrow_test::slurp(path).c_str(), "new");
  assert_int_equal(furrow_test::dir_entries(dir).size(), 1);
}

void atomic_write_errors_name_the_file(void**) {
  std::string error;
  assert_false(files::write_file_atomically(g_dir + "/missing/x.fvol", "data", error));
  assert_true(starts_with(error, g_dir + "/missing/x.fvol: cannot create: No such file"));
  assert_true(files::write_file_atomically(g_dir + "/w.txt", "whole", error));
  assert_string_equal(furrow_test::slurp(g_dir + "/w.txt").c_str(), "whole");
  // Committing over a folder fails and removes the temporary.
  const std::string folder = g_dir + "/a-folder";
  mkdir(folder.c_str(), 0755);
  assert_false(files::write_file_atomically(folder, "x", error));
  assert_true(starts_with(error, folder + ": cannot replace: "));
  for (const std::string& n : furrow_test::dir_entries(g_dir)) assert_true(n.find(".tmp-") == std::string::npos);
}

void keep_on_failure_keeps_the_temporary(void**) {
  const std::string folder = g_dir + "/kept";
  mkdir(folder.c_str(), 0755);
  files::AtomicFile f;
  std::string error;
  assert_true(f.open(folder, error));
  f.keep_on_failure();
  assert_true(f.write("samples"));
  const std::string temp = f.temp_path();
  assert_false(f.commit(error));
  assert_string_equal(furrow_test::slurp(temp).c_str(), "samples");
  unlink(temp.c_str());
}

void output_paths_are_checked_before_work(void**) {
  std::string error;
  assert_true(files::check_output_path(g_dir + "/new.png", error));
  assert_false(files::check_output_path(g_dir, error));
  assert_string_equal(error.c_str(), (g_dir + ": is a folder, not a file").c_str());
  assert_false(files::check_output_path(g_dir + "/no/such/x.png", error));
  assert_true(starts_with(error, g_dir + "/no/such/x.png: cannot write into its folder"));
  assert_false(files::check_output_path("", error));
  assert_string_equal(files::folder_of("a.png").c_str(), ".");
  assert_string_equal(files::folder_of("/a.png").c_str(), "/");
  assert_string_equal(files::folder_of("/x/y/a.png").c_str(), "/x/y");
}

}  // namespace

int main() {
  g_dir = furrow_test::make_temp_dir("files");
  if (g_dir.empty()) return 1;
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(reads_whole_regular_files),
      cmocka_unit_test(refuses_what_is_not_a_regular_file),
      cmocka_unit_test(atomic_file_replaces_only_on_commit),
      cmocka_unit_test(atomic_write_errors_name_the_file),
      cmocka_unit_test(keep_on_failure_keeps_the_temporary),
      cmocka_unit_test(output_paths_are_checked_before_work),
  };
  const int failed = cmocka_run_group_tests(tests, nullptr, nullptr);
  furrow_test::remove_tree(g_dir);
  return failed;
}
