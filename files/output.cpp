// Outputs: the checks made before a command starts, the atomic writer, committing several
// outputs together, and removing temporaries left by errors, signals and killed processes.
#include <dirent.h>
#include <fcntl.h>
#include <limits.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "files/files.hpp"

namespace furrow::files {

namespace {

// ---------------------------------------------------------------------------------------------
// Temporaries a signal handler removes: a fixed table, so the handler needs no allocation or lock.

constexpr int max_live_temporaries = 32;
enum : int { slot_free, slot_filling, slot_live };
struct LiveTemporary {
  std::atomic<int> state{slot_free};
  char path[PATH_MAX];
};
LiveTemporary live_temporaries[max_live_temporaries];

int remember_temporary(const std::string& path) {
  if (path.size() >= PATH_MAX) return -1;
  for (int i = 0; i < max_live_temporaries; ++i) {
    int expected = slot_free;
    if (!live_temporaries[i].state.compare_exchange_strong(expected, slot_filling)) continue;
    std::memcpy(live_temporaries[i].path, path.c_str(), path.size() + 1);
    live_temporaries[i].state.store(slot_live, std::memory_order_release);
    return i;
  }
  return -1;  // a process with this many outputs open at once is not ours; the file is still removed by its owner
}

void forget_slot(int slot) {
  if (slot >= 0) live_temporaries[slot].state.store(slot_free, std::memory_order_release);
}

extern "C" void remove_temporaries_and_die(int sig) {
  for (LiveTemporary& t : live_temporaries)
    if (t.state.load(std::memory_order_acquire) == slot_live) ::unlink(t.path);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

// ---------------------------------------------------------------------------------------------
// Temporaries a killed process left behind: PATH.tmp-XXXXXX that nobody holds locked (every
// AtomicFile holds a lock on its temporary while it is open) and that is not brand new.

constexpr time_t stale_after_seconds = 10;
constexpr std::string_view temp_marker = ".tmp-";
constexpr size_t random_part = 6;  // mkstemp's XXXXXX

std::string base_name(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

bool is_temporary_of(const std::string& name, const std::string& base) {
  if (name.size() != base.size() + temp_marker.size() + random_part) return false;
  if (name.compare(0, base.size(), base) != 0 || name.compare(base.size(), temp_marker.size(), temp_marker) != 0)
    return false;
  for (size_t i = name.size() - random_part; i < name.size(); ++i) {
    const char c = name[i];
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'))) return false;
  }
  return true;
}

void remove_stale_temporaries(const std::string& path) {
  const std::string folder = folder_of(path), base = base_name(path);
  DIR* dir = ::opendir(folder.c_str());
  if (!dir) return;
  const time_t now = ::time(nullptr);
  while (const dirent* e = ::readdir(dir)) {
    if (!is_temporary_of(e->d_name, base)) continue;
    const std::string full = folder + "/" + e->d_name;
    const int fd = ::open(full.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) continue;
    struct stat st {};
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_mtime + stale_after_seconds < now &&
        ::flock(fd, LOCK_EX | LOCK_NB) == 0)
      ::unlink(full.c_str());
    ::close(fd);
  }
  ::closedir(dir);
}

void sync_folder(const std::string& path) {
  const int dir = ::open(folder_of(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

const char* kind_of(mode_t mode) {
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// ---------------------------------------------------------------------------------------------
// Which file a name means: an existing file by its device and inode (links followed); a file
// still to be made by its folder's and its own name.

struct Identity {
  bool known = false;
  dev_t dev = 0;
  ino_t ino = 0;
  std::string name;  // empty for an existing file
  friend bool operator==(const Identity& a, const Identity& b) {
    return a.known && b.known && a.dev == b.dev && a.ino == b.ino && a.name == b.name;
  }
};

Identity identity_of(const std::string& path) {
  Identity id;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    id = {true, st.st_dev, st.st_ino, {}};
  } else if (::stat(folder_of(path).c_str(), &st) == 0) {
    id = {true, st.st_dev, st.st_ino, base_name(path)};
  }
  return id;
}

}  // namespace

void remove_temporaries_on_signals() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) {
    struct sigaction sa {};
    sa.sa_handler = remove_temporaries_and_die;
    sigemptyset(&sa.sa_mask);
    sigaction(sig, &sa, nullptr);
  }
}

bool check_output_path(const std::string& path, std::string& error) {
  if (path.empty()) {
    error = "output path is empty";
    return false;
  }
  if (path == standard_output) return true;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) {
      error = printable(path) + ": is a folder, not a file";
      return false;
    }
    if (!S_ISREG(st.st_mode)) {
      error = printable(path) + ": is " + kind_of(st.st_mode) + ", not a regular file: refusing to replace it";
      return false;
    }
  }
  const std::string folder = folder_of(path);
  if (::stat(folder.c_str(), &st) != 0) {
    error = error_text(path, "cannot write into its folder", errno);
    return false;
  }
  if (!S_ISDIR(st.st_mode)) {
    error = printable(path) + ": " + printable(folder) + " is not a folder";
    return false;
  }
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    error = error_text(path, "cannot write into its folder", errno);
    return false;
  }
  return true;
}

bool check_outputs(const std::vector<std::string>& inputs, const std::vector<std::string>& outputs, std::string& error) {
  for (const std::string& out : outputs)
    if (!check_output_path(out, error)) return false;
  for (size_t i = 0; i < outputs.size(); ++i) {
    const bool to_stdout = outputs[i] == standard_output;
    const Identity id = to_stdout ? Identity{} : identity_of(outputs[i]);
    for (const std::string& in : inputs) {
      // Only existing inputs are files (a model may be "builtin:head").
      struct stat st {};
      if (!to_stdout && in != standard_output && ::stat(in.c_str(), &st) == 0 && identity_of(in) == id) {
        error = printable(outputs[i]) + ": is the input " + printable(in) + " (the same file): refusing to overwrite it";
        return false;
      }
    }
    for (size_t j = 0; j < i; ++j) {
      if ((to_stdout && outputs[j] == standard_output) || (!to_stdout && identity_of(outputs[j]) == id)) {
        error = printable(outputs[i]) + ": is given for two outputs (also as " + printable(outputs[j]) + ")";
        return false;
      }
    }
  }
  return true;
}

AtomicFile::~AtomicFile() { discard(); }

bool AtomicFile::open(const std::string& path, std::string& error, std::string_view suffix) {
  discard();
  path_ = path;
  error_.clear();
  keep_on_failure_ = prepared_ = false;
  to_stdout_ = path == standard_output;
  if (to_stdout_) {
    fd_ = ::fcntl(STDOUT_FILENO, F_DUPFD_CLOEXEC, 0);
    if (fd_ < 0) error = error_text("standard output", "cannot write", errno);
    return fd_ >= 0;
  }
  if (suffix.empty()) remove_stale_temporaries(path);
  temp_ = path + std::string(temp_marker) + "XXXXXX";
  temp_ += suffix;
  fd_ = ::mkostemps(temp_.data(), int(suffix.size()), O_CLOEXEC);
  if (fd_ < 0) {
    error = error_text(path, "cannot create", errno);
    temp_.clear();
    return false;
  }
  slot_ = remember_temporary(temp_);
  ::flock(fd_, LOCK_EX | LOCK_NB);  // ours alone: a later writer sees it is not stale
  // mkstemp makes the file private; the result is an ordinary file, as open(2) would make it.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  if (::fchmod(fd_, 0666 & ~mask) != 0) {
    error = error_text(path, "cannot set permissions", errno);
    discard();
    return false;
  }
  return true;
}

bool AtomicFile::note_failure(const char* what) {
  if (error_.empty()) error_ = error_text(to_stdout_ ? std::string("standard output") : path_, what, errno);
  return false;
}

bool AtomicFile::write(std::string_view bytes) {
  if (fd_ < 0 || !error_.empty()) return false;
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return note_failure("write failed");
    if (n == 0) {
      errno = ENOSPC;
      return note_failure("write failed");
    }
    done += size_t(n);
  }
  return true;
}

bool AtomicFile::sync() {
  if (fd_ < 0 || !error_.empty()) return false;
  if (to_stdout_) return true;  // a pipe or terminal: nothing to make durable
  return ::fdatasync(fd_) == 0 || note_failure("cannot sync");
}

void AtomicFile::forget_temporary() {
  forget_slot(slot_);
  slot_ = -1;
  temp_.clear();
}

bool AtomicFile::prepare(std::string& error) {
  if (fd_ < 0) {
    error = path_.empty() ? "no file is open" : printable(path_) + ": no file is open";
    return false;
  }
  if (error_.empty() && !to_stdout_ && ::fsync(fd_) != 0) note_failure("cannot sync");
  if (::close(fd_) != 0 && !to_stdout_) note_failure("cannot close");
  fd_ = -1;
  if (error_.empty()) {
    prepared_ = true;
    return true;
  }
  error = error_;
  if (!keep_on_failure_ && !temp_.empty()) ::unlink(temp_.c_str());
  forget_temporary();
  return false;
}

bool AtomicFile::publish(std::string& error) {
  if (!prepared_) {
    error = printable(path_) + ": not ready to be put in place";
    return false;
  }
  prepared_ = false;
  if (to_stdout_) return true;
  // Never replace what is not a regular file (a device node given as output, or one that took
  // the name meanwhile).
  struct stat st {};
  if (::stat(path_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    error = printable(path_) + ": is " + (S_ISDIR(st.st_mode) ? "a folder" : kind_of(st.st_mode)) +
            ", not a regular file: refusing to replace it";
  } else if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    error = error_text(path_, "cannot replace", errno);
  } else {
    forget_temporary();
    sync_folder(path_);
    return true;
  }
  if (!keep_on_failure_) ::unlink(temp_.c_str());
  forget_temporary();
  return false;
}

bool AtomicFile::commit(std::string& error) { return prepare(error) && publish(error); }

void AtomicFile::discard() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  prepared_ = false;
  if (!temp_.empty()) ::unlink(temp_.c_str());
  forget_temporary();
}

bool commit_together(std::initializer_list<AtomicFile*> outputs, std::string& error) {
  bool ok = true;
  for (AtomicFile* f : outputs)
    if (ok && !f->prepare(error)) ok = false;
  if (ok) {
    for (AtomicFile* f : outputs)
      if (ok && !f->publish(error)) ok = false;
  }
  if (!ok)
    for (AtomicFile* f : outputs) f->discard();
  return ok;
}

bool write_file_atomically(const std::string& path, std::string_view bytes, std::string& error) {
  AtomicFile file;
  if (!file.open(path, error)) return false;
  file.write(bytes);
  return file.commit(error);
}

bool copy_file_atomically(const std::string& from, const std::string& to, std::string& error) {
  const int in = ::open(from.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  struct stat st {};
  if (in < 0 || ::fstat(in, &st) != 0 || !S_ISREG(st.st_mode)) {
    error = in < 0 ? error_text(from, "cannot open", errno) : printable(from) + ": not a regular file";
    if (in >= 0) ::close(in);
    return false;
  }
  AtomicFile out;
  bool ok = out.open(to, error);
  char chunk[64 * 1024];
  while (ok) {
    const ssize_t n = ::read(in, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      error = error_text(from, "read error", errno);
      ok = false;
    } else if (n == 0) {
      break;
    } else if (!out.write(chunk, size_t(n))) {
      error = out.error();
      ok = false;
    }
  }
  ::close(in);
  return ok && out.commit(error);
}

bool move_file(const std::string& from, const std::string& to, std::string& error) {
  if (std::rename(from.c_str(), to.c_str()) == 0) {
    sync_folder(to);
    return true;
  }
  if (errno != EXDEV) {
    error = error_text(to, ("cannot move " + printable(from) + " here").c_str(), errno);
    return false;
  }
  if (!copy_file_atomically(from, to, error)) return false;
  ::unlink(from.c_str());
  return true;
}

}  // namespace furrow::files
