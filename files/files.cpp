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

std::string with_reason(const std::string& path, const char* what, int err) { return error_text(path, what, err); }

// Opening a FIFO for reading would wait for a writer: open without blocking, then look at what
// it is before reading anything. A file still growing (a recording in progress) is read to its
// end, within the limit.
template <class Bytes>
bool read_whole(const std::string& path, uint64_t max_bytes, Bytes& out, std::string& error, bool head_only = false) {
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
  if (uint64_t(st.st_size) > max_bytes && !head_only) return too_large(uint64_t(st.st_size));
  out.resize(size_t(std::min<uint64_t>(uint64_t(st.st_size), max_bytes)) + 1);
  size_t got = 0;
  for (;;) {
    if (head_only && got >= max_bytes) break;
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
  if (head_only && got > max_bytes) got = size_t(max_bytes);
  if (got > max_bytes) return too_large(got);
  out.resize(got);
  return true;
}


}  // namespace

std::string error_text(const std::string& path, const char* what, int err) {
  return printable(path) + ": " + what + ": " + std::strerror(err);
}

std::string printable(std::string_view text, size_t max_length) {
  std::string out;
  for (unsigned char c : text.substr(0, max_length)) out += (c < 0x20 || c == 0x7f) ? '?' : char(c);
  if (text.size() > max_length) out += "...";
  return out;
}

bool read_file(const std::string& path, uint64_t max_bytes, std::vector<uint8_t>& out, std::string& error) {
  return read_whole(path, max_bytes, out, error);
}

bool read_file(const std::string& path, uint64_t max_bytes, std::string& out, std::string& error) {
  return read_whole(path, max_bytes, out, error);
}

bool read_head(const std::string& path, uint64_t max_bytes, std::string& out, std::string& error) {
  return read_whole(path, max_bytes, out, error, true);
}

std::string folder_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

bool make_folders(const std::string& path, unsigned mode, std::string& error) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) return true;
    error = printable(path) + ": not a folder";
    return false;
  }
  const std::string parent = folder_of(path);
  if (parent != path && parent != "." && parent != "/" && !make_folders(parent, mode, error)) return false;
  if (::mkdir(path.c_str(), mode_t(mode)) != 0 && errno != EEXIST) {
    error = with_reason(path, "cannot make the folder", errno);
    return false;
  }
  return true;
}

}  // namespace furrow::files
