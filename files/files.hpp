// Files on the host: reading a whole file with a size limit, and writing outputs so that no
// reader (and no crash, signal or full disk) ever sees one half-written, and no input is ever
// overwritten.
//
// Every subcommand, the pen-input layer and the scan module read and write through these
// helpers, so the rules hold everywhere:
// - an input must be a regular file no larger than its limit (a FIFO or device is refused at
//   once, without waiting on it);
// - an output is checked before any long work (its folder writable; not a folder, device, FIFO
//   or socket; not the same file as an input or as another output, by device and inode), then
//   written to a temporary file beside it and renamed over it only when complete; the outputs of
//   one command are committed together or not at all;
// - a temporary is removed on an error, when the process is ended by a signal, and (if a killed
//   process left one behind) the next time that output is written.
// Errors are one line, "PATH: problem: reason".
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace furrow::files {

// ---------------------------------------------------------------------------------------------
// Reading

// Reads the whole of a regular file of at most `max_bytes`. False with `error` set otherwise.
bool read_file(const std::string& path, uint64_t max_bytes, std::vector<uint8_t>& out, std::string& error);
bool read_file(const std::string& path, uint64_t max_bytes, std::string& out, std::string& error);
// The first `max_bytes` of a regular file (all of it when shorter), to tell what it is before
// deciding how much of it may be read.
bool read_head(const std::string& path, uint64_t max_bytes, std::string& out, std::string& error);

// ---------------------------------------------------------------------------------------------
// Writing

// An output of "-" is standard output: written as it comes, nothing to rename.
inline constexpr std::string_view standard_output = "-";

// Fails early, before any long work, when `path` could not be written: its folder is missing or
// not writable, or `path` names a folder, a device, a FIFO or a socket (never replaced).
bool check_output_path(const std::string& path, std::string& error);
// check_output_path for each output, and no output the same file as an input or another output.
bool check_outputs(const std::vector<std::string>& inputs, const std::vector<std::string>& outputs, std::string& error);

// One output file, written through a temporary file beside it (PATH.tmp-XXXXXX, or with the
// given suffix after the random part) and renamed into place by commit(). Destroyed without a
// commit, it removes the temporary: an error leaves nothing behind.
class AtomicFile {
 public:
  AtomicFile() = default;
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Creates the temporary file, readable by others as an ordinary file would be; first removes
  // temporaries of this output that a killed process left behind.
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
  // The two halves of commit(), for outputs committed together: prepare() syncs and closes the
  // temporary (everything that can fail for want of space); publish() renames it into place.
  bool prepare(std::string& error);
  bool publish(std::string& error);
  // Closes and removes the temporary.
  void discard();
  // From now on a failed commit leaves the temporary file in place instead of removing it (a
  // recording whose samples must not be lost when the rename fails).
  void keep_on_failure() { keep_on_failure_ = true; }

 private:
  bool note_failure(const char* what);
  void forget_temporary();
  std::string path_, temp_, error_;
  int fd_ = -1;
  int slot_ = -1;  // in the signal handler's list of temporaries
  bool to_stdout_ = false;
  bool prepared_ = false;
  bool keep_on_failure_ = false;
};

// Every file prepared, then every one published: if any cannot be written in full, none is
// renamed into place and every temporary is removed.
bool commit_together(std::initializer_list<AtomicFile*> outputs, std::string& error);

// The whole of `bytes` as the new content of `path`, through an AtomicFile.
bool write_file_atomically(const std::string& path, std::string_view bytes, std::string& error);

// A copy of the regular file `from` as `to`, read and written a chunk at a time (memory does not
// grow with the file), through an AtomicFile: `to` appears whole or not at all.
bool copy_file_atomically(const std::string& from, const std::string& to, std::string& error);
// Renames `from` to `to` and syncs `to`'s folder; across file systems, copy_file_atomically and
// then `from` is removed. On failure `from` is left as it was.
bool move_file(const std::string& from, const std::string& to, std::string& error);

// Makes the folder `path` and any missing folders above it, new ones with `mode` (a state or
// cache folder of the program's own). True when it is (or already was) a folder.
bool make_folders(const std::string& path, unsigned mode, std::string& error);

// Removes the temporaries of the open AtomicFiles when SIGINT, SIGTERM, SIGHUP or SIGQUIT ends
// the process, then ends it as the signal would have. A command that handles those signals
// itself (stopping cleanly, so destructors remove its temporaries) installs its handlers after.
void remove_temporaries_on_signals();

// ---------------------------------------------------------------------------------------------
// Names

// "PATH: what: reason" with the reason from errno `err`.
std::string error_text(const std::string& path, const char* what, int err);
// A name (a path, a spec) made safe for a one-line message: control characters become '?', and
// more than `max_length` characters are cut, ending in "...".
std::string printable(std::string_view text, size_t max_length = 200);
// The folder part of a path ("." for a bare name, "/" for a file in the root).
std::string folder_of(const std::string& path);

}  // namespace furrow::files
