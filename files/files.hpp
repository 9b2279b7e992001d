// Files on the host: reading a whole file with a size limit, and writing one so that no reader
// (and no crash) ever sees it half-written.
//
// Every subcommand, the pen-input layer and the scan module read and write through these two
// helpers, so the rules hold everywhere: an input must be a regular file no larger than its
// limit; an output is written to a temporary file beside it, flushed, and renamed over it only
// when complete (then the folder is synced so the rename survives a power cut). Errors are one
// line, "PATH: problem: reason".
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace furrow::files {

// Reads the whole of a regular file of at most `max_bytes`. False with `error` set otherwise.
bool read_file(const std::string& path, uint64_t max_bytes, std::vector<uint8_t>& out, std::string& error);
bool read_file(const std::string& path, uint64_t max_bytes, std::string& out, std::string& error);

// Fails early, before any long work, when `path` could not be written: its folder is missing or
// not writable, or `path` names a folder.
bool check_output_path(const std::string& path, std::string& error);

// One output file, written through a temporary file beside it (PATH.tmp-XXXXXX, or with the
// given suffix after the random part) and renamed into place by commit(). Destroyed without a
// commit, it removes the temporary: an error leaves nothing behind.
class AtomicFile {
 public:
  AtomicFile() = default;
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Creates the temporary file, readable by others as an ordinary file would be.
  bool open(const std::string& path, std::string& error, std::string_view suffix = "");
  bool is_open() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_; }

  // Writes all of `bytes`; false (and error() says why) on the first failure.
  bool write(std::string_view bytes);
  bool write(const void* data, size_t size) { return write(std::string_view(static_cast<const char*>(data), size)); }
  // Forces what was written onto the disk (fdatasync).
  bool sync();
  const std::string& error() const { return error_; }

  // Syncs, closes and renames the temporary file over `path`, then syncs the folder. On failure
  // the temporary is removed and `error` says why (the first write error, if there was one).
  bool commit(std::string& error);
  // Closes and removes the temporary.
  void discard();
  // From now on a failed commit leaves the temporary file in place instead of removing it (a
  // recording whose samples must not be lost when the rename fails).
  void keep_on_failure() { keep_on_failure_ = true; }

 private:
  bool note_failure(const char* what);
  std::string path_, temp_, error_;
  int fd_ = -1;
  bool keep_on_failure_ = false;
};

// The whole of `bytes` as the new content of `path`, through an AtomicFile.
bool write_file_atomically(const std::string& path, std::string_view bytes, std::string& error);

// The folder part of a path ("." for a bare name, "/" for a file in the root).
std::string folder_of(const std::string& path);

}  // namespace furrow::files
