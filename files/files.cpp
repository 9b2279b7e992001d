#include "files/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace furrow::files {

namespace {

// A path made safe for a one-line message: control characters become '?'.
std::string printable(const std::string& path) {
  std::string out = path;
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return out;
}

std::string with_reason(const std::string& path, const char* what, int err) {
  return printable(path) + ": " + what + ": " + std::strerror(err);
}

// Opening a FIFO for reading would wait for a writer: open without blocking, then look at what
// it is before reading anything. A file still growing (a recording in progress) is read to its
// end, within the limit.
template <class Bytes>
bool read_whole(const std::string& path, uint64_t max_bytes, Bytes& out, std::string& error) {
  out.clear();
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error = with_reason(path, "cannot open", errno);
    return false;
  }
  struct stat st {};
  const bool stat_ok = ::fstat(fd, &st) == 0;
  if (!stat_ok || !S_ISREG(st.st_mode)) {
    ::close(fd);
    error = printable(path) + (stat_ok && S_ISDIR(st.st_mode) ? ": is a directory, not a regular file" : ": not a regular file");
    return false;
  }
  const auto too_large = [&](uint64_t size) {
    ::close(fd);
    out.clear();
    error = printable(path) + ": too large (" + std::to_string(size) + " bytes, at most " + std::to_string(max_bytes) + ")";
    return false;
  };
  if (uint64_t(st.st_size) > max_bytes) return too_large(uint64_t(st.st_size));
  out.resize(size_t(st.st_size) + 1);
  size_t got = 0;
  for (;;) {
    if (got == out.size()) {
      if (got > max_bytes) return too_large(got);
      out.resize(std::min<uint64_t>(max_bytes + 1, uint64_t(out.size()) * 2));
    }
    const ssize_t n = ::read(fd, &out[got], out.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      error = with_reason(path, "read error", errno);
      ::close(fd);
      out.clear();
      return false;
    }
    if (n == 0) break;
    got += size_t(n);
  }
  ::close(fd);
  if (got > max_bytes) return too_large(got);
  out.resize(got);
  return true;
}

void sync_folder(const std::string& path) {
  const int dir = ::open(folder_of(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

}  // namespace

bool read_file(const std::string& path, uint64_t max_bytes, std::vector<uint8_t>& out, std::string& error) {
  return read_whole(path, max_bytes, out, error);
}

bool read_file(const std::string& path, uint64_t max_bytes, std::string& out, std::string& error) {
  return read_whole(path, max_bytes, out, error);
}

std::string folder_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

bool check_output_path(const std::string& path, std::string& error) {
  if (path.empty()) {
    error = "output path is empty";
    return false;
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    error = printable(path) + ": is a folder, not a file";
    return false;
  }
  const std::string folder = folder_of(path);
  if (::stat(folder.c_str(), &st) != 0) {
    error = with_reason(path, "cannot write into its folder", errno);
    return false;
  }
  if (!S_ISDIR(st.st_mode)) {
    error = printable(path) + ": " + printable(folder) + " is not a folder";
    return false;
  }
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    error = with_reason(path, "cannot write into its folder", errno);
    return false;
  }
  return true;
}

AtomicFile::~AtomicFile() { discard(); }

bool AtomicFile::open(const std::string& path, std::string& error, std::string_view suffix) {
  discard();
  path_ = path;
  error_.clear();
  keep_on_failure_ = false;
  temp_ = path + ".tmp-XXXXXX";
  temp_ += suffix;
  fd_ = ::mkstemps(temp_.data(), int(suffix.size()));
  if (fd_ < 0) {
    error = with_reason(path, "cannot create", errno);
    temp_.clear();
    return false;
  }
  ::fcntl(fd_, F_SETFD, FD_CLOEXEC);
  // mkstemp makes the file private; the result is an ordinary file, as open(2) would make it.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  if (::fchmod(fd_, 0666 & ~mask) != 0) {
    error = with_reason(path, "cannot set permissions", errno);
    discard();
    return false;
  }
  return true;
}

bool AtomicFile::note_failure(const char* what) {
  if (error_.empty()) error_ = with_reason(path_, what, errno);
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
  return ::fdatasync(fd_) == 0 || note_failure("cannot sync");
}

bool AtomicFile::commit(std::string& error) {
  if (fd_ < 0) {
    error = path_.empty() ? "no file is open" : printable(path_) + ": no file is open";
    return false;
  }
  if (error_.empty() && ::fsync(fd_) != 0) note_failure("cannot sync");
  if (::close(fd_) != 0) note_failure("cannot close");
  fd_ = -1;
  if (error_.empty() && std::rename(temp_.c_str(), path_.c_str()) != 0) note_failure("cannot replace");
  if (!error_.empty()) {
    error = error_;
    if (!keep_on_failure_) ::unlink(temp_.c_str());
    temp_.clear();
    return false;
  }
  temp_.clear();
  sync_folder(path_);
  return true;
}

void AtomicFile::discard() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!temp_.empty()) ::unlink(temp_.c_str());
  temp_.clear();
}

bool write_file_atomically(const std::string& path, std::string_view bytes, std::string& error) {
  AtomicFile file;
  if (!file.open(path, error)) return false;
  file.write(bytes);
  return file.commit(error);
}

}  // namespace furrow::files
