// files/: whole-file reads with a limit (regular files only, FIFOs refused without waiting for a
// writer) and the atomic writer (nothing half-written, nothing left behind on failure).
#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <ctime>

#include <cstdint>
#include <string>
#include <vector>

#include "files/files.hpp"
#include "tests/support/files.hpp"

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
    assert_string_equal(furrow_test::read_file(path).c_str(), "old contents");
    assert_int_equal(furrow_test::dir_entries(dir).size(), 2);
    assert_true(f.commit(error));
  }
  assert_string_equal(furrow_test::read_file(path).c_str(), "new");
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
  assert_string_equal(furrow_test::read_file(path).c_str(), "new");
  assert_int_equal(furrow_test::dir_entries(dir).size(), 1);
}

void atomic_write_errors_name_the_file(void**) {
  std::string error;
  assert_false(files::write_file_atomically(g_dir + "/missing/x.fvol", "data", error));
  assert_true(starts_with(error, g_dir + "/missing/x.fvol: cannot create: No such file"));
  assert_true(files::write_file_atomically(g_dir + "/w.txt", "whole", error));
  assert_string_equal(furrow_test::read_file(g_dir + "/w.txt").c_str(), "whole");
  // Committing over a folder fails and removes the temporary.
  const std::string folder = g_dir + "/a-folder";
  mkdir(folder.c_str(), 0755);
  assert_false(files::write_file_atomically(folder, "x", error));
  assert_string_equal(error.c_str(), (folder + ": is a folder, not a regular file: refusing to replace it").c_str());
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
  assert_string_equal(furrow_test::read_file(temp).c_str(), "samples");
  unlink(temp.c_str());
}

// Within one file system a rename; across two (tmpfs in /dev/shm, when the machine has it) a
// copy a chunk at a time, through a temporary, and the source removed. A failed move leaves the
// source as it was.
void files_are_moved_whole_within_and_across_file_systems(void**) {
  std::string bytes;
  for (int i = 0; bytes.size() < 200'000; ++i) bytes += "line " + std::to_string(i) + "\n";  // several chunks
  const std::string from = g_dir + "/spool", to = g_dir + "/moved";
  furrow_test::write_text(from, bytes);
  struct stat before {}, after {};
  assert_int_equal(stat(from.c_str(), &before), 0);
  std::string error;
  assert_true(files::move_file(from, to, error));
  assert_int_equal(stat(to.c_str(), &after), 0);
  assert_int_equal(after.st_ino, before.st_ino);  // renamed, not copied
  assert_int_equal(access(from.c_str(), F_OK), -1);

  assert_true(files::copy_file_atomically(to, g_dir + "/copy", error));
  assert_true(furrow_test::read_file(g_dir + "/copy") == bytes);
  assert_true(furrow_test::read_file(to) == bytes);

  assert_false(files::move_file(to, g_dir + "/missing/x", error));
  assert_true(starts_with(error, g_dir + "/missing/x: cannot move " + to + " here: No such file"));
  assert_false(files::copy_file_atomically(g_dir + "/absent", g_dir + "/y", error));
  assert_true(starts_with(error, g_dir + "/absent: cannot open: No such file"));
  assert_true(furrow_test::read_file(to) == bytes);

  struct stat shm {};
  if (stat("/dev/shm", &shm) != 0 || shm.st_dev == after.st_dev || access("/dev/shm", W_OK) != 0) return;
  std::string elsewhere = "/dev/shm/furrow-test_files-XXXXXX";
  assert_non_null(mkdtemp(elsewhere.data()));
  assert_true(files::move_file(to, elsewhere + "/moved", error));
  assert_true(furrow_test::read_file(elsewhere + "/moved") == bytes);
  assert_int_equal(access(to.c_str(), F_OK), -1);
  assert_int_equal(furrow_test::dir_entries(elsewhere).size(), 1);  // no temporary left
  furrow_test::remove_tree(elsewhere);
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


void outputs_that_are_not_regular_files_are_refused(void**) {
  std::string error;
  // check_output_path only looks, so /dev/null itself is safe to ask about.
  assert_false(files::check_output_path("/dev/null", error));
  assert_string_equal(error.c_str(), "/dev/null: is a device, not a regular file: refusing to replace it");
  const std::string fifo = g_dir + "/out-fifo";
  assert_int_equal(mkfifo(fifo.c_str(), 0600), 0);
  assert_false(files::check_output_path(fifo, error));
  assert_true(error.find("is a FIFO, not a regular file") != std::string::npos);
  // Even when it slips past the check, a commit never renames over it.
  files::AtomicFile f;
  assert_true(f.open(fifo, error));
  assert_true(f.write("x"));
  assert_false(f.commit(error));
  struct stat st {};
  assert_int_equal(lstat(fifo.c_str(), &st), 0);
  assert_true(S_ISFIFO(st.st_mode));
  for (const std::string& n : furrow_test::dir_entries(g_dir)) assert_true(n.find("out-fifo.tmp-") == std::string::npos);
  assert_true(files::check_output_path("-", error));
}

void outputs_are_compared_with_inputs_by_identity(void**) {
  const std::string dir = g_dir + "/identity";
  mkdir(dir.c_str(), 0755);
  const std::string scan = dir + "/a.xyz";
  furrow_test::write_text(scan, "0 0 0\n");
  const std::string link = dir + "/link.xyz";
  assert_int_equal(symlink(scan.c_str(), link.c_str()), 0);
  std::string error;
  assert_false(files::check_outputs({scan}, {dir + "/./a.xyz"}, error));
  assert_string_equal(error.c_str(), (dir + "/./a.xyz: is the input " + scan + " (the same file): refusing to overwrite it").c_str());
  assert_false(files::check_outputs({scan}, {link}, error));
  assert_false(files::check_outputs({link}, {scan}, error));
  assert_true(files::check_outputs({scan}, {dir + "/out.fvol"}, error));
  // Two outputs that are one file, existing or not.
  assert_false(files::check_outputs({}, {dir + "/h.x", dir + "/./h.x"}, error));
  assert_string_equal(error.c_str(), (dir + "/./h.x: is given for two outputs (also as " + dir + "/h.x)").c_str());
  assert_false(files::check_outputs({}, {scan, link}, error));
  assert_false(files::check_outputs({}, {"-", "-"}, error));
  assert_true(files::check_outputs({"-"}, {"-"}, error));
}

void stale_temporaries_are_removed_on_the_next_write(void**) {
  const std::string dir = g_dir + "/stale";
  mkdir(dir.c_str(), 0755);
  const std::string out = dir + "/out.fvol";
  const std::string stale = out + ".tmp-Ab12Cd", fresh = out + ".tmp-Zz99Yy", held = out + ".tmp-Hh00Hh";
  const std::string partial = out + ".tmp-Pp11Pp.partial", other = dir + "/other.fvol.tmp-Ab12Cd";
  for (const std::string& p : {stale, fresh, held, partial, other}) furrow_test::write_text(p, "left behind");
  // Left by a killed process a minute ago: nobody holds it.
  const timespec old[2] = {{time(nullptr) - 60, 0}, {time(nullptr) - 60, 0}};
  for (const std::string& p : {stale, held, partial, other}) utimensat(AT_FDCWD, p.c_str(), old, 0);
  // Still being written by another process: it holds the lock.
  const int lock = open(held.c_str(), O_RDONLY);
  assert_int_equal(flock(lock, LOCK_EX), 0);
  std::string error;
  assert_true(files::write_file_atomically(out, "new", error));
  close(lock);
  struct stat st {};
  assert_int_not_equal(stat(stale.c_str(), &st), 0);  // removed
  assert_int_equal(stat(fresh.c_str(), &st), 0);      // too new to be sure
  assert_int_equal(stat(held.c_str(), &st), 0);       // its writer is alive
  assert_int_equal(stat(partial.c_str(), &st), 0);    // a recording's samples are never removed
  assert_int_equal(stat(other.c_str(), &st), 0);      // another output's
  assert_string_equal(furrow_test::read_file(out).c_str(), "new");
}

void outputs_of_one_command_are_committed_together(void**) {
  const std::string dir = g_dir + "/together";
  mkdir(dir.c_str(), 0755);
  std::string error;
  {
    files::AtomicFile png, svg;
    assert_true(png.open(dir + "/out.png", error));
    assert_true(svg.open(dir + "/out.svg", error));
    assert_true(png.write("png"));
    assert_true(svg.write("svg"));
    assert_true(files::commit_together({&png, &svg}, error));
  }
  assert_string_equal(furrow_test::read_file(dir + "/out.png").c_str(), "png");
  assert_string_equal(furrow_test::read_file(dir + "/out.svg").c_str(), "svg");
  // The second cannot be written in full (the file size limit stands in for a full disk): the
  // first is not put in place either, and no temporary is left.
  signal(SIGXFSZ, SIG_IGN);
  rlimit saved {};
  getrlimit(RLIMIT_FSIZE, &saved);
  rlimit small = saved;
  small.rlim_cur = 4096;
  setrlimit(RLIMIT_FSIZE, &small);
  {
    files::AtomicFile png, svg;
    assert_true(png.open(dir + "/out.png", error));
    assert_true(svg.open(dir + "/out.svg", error));
    assert_true(png.write("new png"));
    assert_false(svg.write(std::string(8192, 's')));
    assert_false(files::commit_together({&png, &svg}, error));
    assert_true(error.find(dir + "/out.svg: write failed: File too large") == 0);
  }
  setrlimit(RLIMIT_FSIZE, &saved);
  assert_string_equal(furrow_test::read_file(dir + "/out.png").c_str(), "png");
  assert_string_equal(furrow_test::read_file(dir + "/out.svg").c_str(), "svg");
  assert_int_equal(furrow_test::dir_entries(dir).size(), 2);
}

void a_signal_removes_the_temporaries(void**) {
  const std::string dir = g_dir + "/signal";
  mkdir(dir.c_str(), 0755);
  const pid_t child = fork();
  if (child == 0) {
    files::remove_temporaries_on_signals();
    files::AtomicFile f;
    std::string error;
    if (!f.open(dir + "/big.fvol", error)) _exit(3);
    f.write(std::string(100000, 'v'));
    raise(SIGTERM);
    _exit(4);  // not reached: the signal ends the process
  }
  int status = 0;
  assert_int_equal(waitpid(child, &status, 0), child);
  assert_true(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
  assert_int_equal(furrow_test::dir_entries(dir).size(), 0);
}

void standard_output_is_written_as_it_comes(void**) {
  const std::string path = g_dir + "/stdout.txt";
  fflush(stdout);
  const int saved = dup(STDOUT_FILENO);
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  dup2(fd, STDOUT_FILENO);
  close(fd);
  std::string error;
  const bool ok = files::write_file_atomically("-", "to the stream", error);
  dup2(saved, STDOUT_FILENO);
  close(saved);
  assert_true(ok);
  assert_string_equal(furrow_test::read_file(path).c_str(), "to the stream");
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
      cmocka_unit_test(files_are_moved_whole_within_and_across_file_systems),
      cmocka_unit_test(output_paths_are_checked_before_work),
      cmocka_unit_test(outputs_that_are_not_regular_files_are_refused),
      cmocka_unit_test(outputs_are_compared_with_inputs_by_identity),
      cmocka_unit_test(stale_temporaries_are_removed_on_the_next_write),
      cmocka_unit_test(outputs_of_one_command_are_committed_together),
      cmocka_unit_test(a_signal_removes_the_temporaries),
      cmocka_unit_test(standard_output_is_written_as_it_comes),
  };
  const int failed = cmocka_run_group_tests(tests, nullptr, nullptr);
  furrow_test::remove_tree(g_dir);
  return failed;
}
