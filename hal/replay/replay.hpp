// The Furrow pen recording (.fpen): a versioned, line-oriented text format, documented in
// docs/RECORDING.md. The replay backend plays it; the recorder writes it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "files/files.hpp"
#include "hal/hal.hpp"

namespace furrow::hal {

inline constexpr int recording_version = 1;
// Longer lines are rejected before they are looked at (a valid line is under 120 characters).
inline constexpr size_t recording_max_line_length = 4096;
// load_recording refuses bigger files: about 5 million samples, 7 hours at 200 Hz.
inline constexpr int64_t recording_max_file_bytes = int64_t(256) << 20;

enum class ReplayPace : uint8_t {
  realtime,  // samples come at their recorded times, relative to the first read()
  fast,      // everything is due at once
};

struct ReplayOptions {
  ReplayPace pace = ReplayPace::realtime;
  // A replay hands over at most this many samples per read(), so a fast replay (or a realtime
  // one after a stall) cannot hold the caller's loop for long; the rest stay due.
  int max_samples_per_read = 2048;
  // Realtime: a pause between two samples longer than this is replayed as this long (0: every
  // pause as recorded), so a recording left running overnight does not hold a live replay.
  int64_t max_pause_us = 0;
};

struct Recording {
  PenDeviceInfo info;
  std::vector<PenSample> samples;
};

// Parses a whole recording. On error returns false, leaves `out` unchanged and sets `error` to
// "LINE: problem" (the caller prefixes the file name).
bool parse_recording(std::string_view text, Recording& out, std::string& error);
// Reads and parses a file; errors are "PATH:LINE: problem" or "PATH: problem".
bool load_recording(const std::string& path, Recording& out, std::string& error);

// Writes the header on open() and one line per sample; flushes each line so an interrupted
// recording keeps every sample written so far (in the temporary file, see docs/RECORDING.md).
// The file it writes always parses: a sample value outside the declared axis range is clamped
// into it, and a timestamp earlier than the previous one (or negative) is raised to it.
class RecordingWriter {
 public:
  RecordingWriter() = default;
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;
  // What close() does after a failed write: a live recording keeps what was written before it
  // (the samples are the visitor's); a conversion writes all or nothing.
  enum class OnFailure : uint8_t { keep_written, write_nothing };
  // Writes to a temporary file beside `path`; close() renames it into place.
  bool open(const std::string& path, const PenDeviceInfo& info, std::string& error,
            OnFailure on_failure = OnFailure::keep_written);
  // False once a write has failed (disk full...); error() says why. Later samples are dropped.
  bool write(const PenSample& s);
  // A comment line ("# text"); control characters become spaces.
  bool write_comment(std::string_view text);
  // Forces what was written so far onto the disk (fdatasync), so a power cut loses nothing
  // before this point. It may take milliseconds on slow storage: call it at natural pauses, such
  // as the end of a stroke, not for every sample.
  bool sync();
  // Syncs and renames the temporary file into place. After a failed write the samples written
  // before the failure are still kept (renamed into place) but close() returns false.
  bool close(std::string& error);
  // Like close(): what was written is kept.
  ~RecordingWriter();

  bool is_open() const { return file_.is_open(); }
  const std::string& temp_path() const { return file_.temp_path(); }
  const std::string& error() const { return error_; }
  int64_t samples_written() const { return samples_; }

 private:
  bool append_line(const std::string& line);

  files::AtomicFile file_;  // plain write(2) per line: a crash cannot leave half a line in a buffer
  PenDeviceInfo info_;
  std::string error_;
  int64_t last_t_us_ = 0;
  int64_t samples_ = 0;
  int64_t good_bytes_ = 0;  // file length after the last complete line
  bool failed_ = false;
  OnFailure on_failure_ = OnFailure::keep_written;
};

// Reads a recording file a chunk at a time, holding one line at a time: memory does not grow
// with the recording. Errors are "PATH:LINE: problem", as load_recording's.
class RecordingParser;
class RecordingReader {
 public:
  RecordingReader();
  ~RecordingReader();
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;

  // Opens the file and reads its header.
  bool open(const std::string& path, std::string& error);
  const PenDeviceInfo& info() const { return info_; }
  // The next sample; false at the end, or at a bad line (then error() says which).
  bool next(PenSample& out);
  const std::string& error() const { return error_; }

 private:
  static constexpr size_t read_chunk = 64 * 1024;
  bool stop(std::string& error, const std::string& problem);
  bool next_file_line(std::string_view& line, std::string& error);
  bool read_ahead(std::string& error);

  std::string path_, error_;
  int fd_ = -1;
  std::unique_ptr<RecordingParser> parser_;
  PenDeviceInfo info_;
  std::string buffer_;
  size_t used_ = 0;
  bool eof_ = false, at_end_ = false;
  PenSample next_{};
  bool has_next_ = false;
};

// Reads a whole file through a RecordingReader: its device and how many samples it holds.
bool validate_recording_file(const std::string& path, PenDeviceInfo& info, uint64_t& samples, std::string& error);

// What makes a device's axes unusable ("invalid x range 40000..32767 (resolution 235)"), or
// empty when every axis has min <= max and a resolution >= 0; recordings and imports check it.
std::string device_axes_problem(const PenDeviceInfo& info);

// Complete lines, each ending in '\n': format_recording_header(info) followed by format_sample
// for each sample is a recording that parse_recording reads back exactly. Control characters in
// the device name become spaces, surrounding blanks are dropped and it is cut to 256 bytes;
// buttons above button_stylus3 are not recorded.
std::string format_recording_header(const PenDeviceInfo& info);
std::string format_sample(const PenSample& s);

// A replay source over a parsed recording: realtime plays the samples at their recorded times
// (the first sample is due at the first read(), the others at their offsets from it, pauses cut
// to max_pause_us), fast makes them all due at once. Each read() hands over at most
// `max_samples_per_read`. Samples keep their recorded timestamps.
std::unique_ptr<PenSource> make_replay_source(Recording recording, const ReplayOptions& options);
// The same for a file, checked whole (so a bad line anywhere is refused at once; `checked` says
// the caller has just done that with validate_recording_file) and then read as it plays: a
// recording of millions of samples replays in a few kilobytes. A file that changes afterwards
// and turns bad fails the replay at that line.
std::unique_ptr<PenSource> open_replay_file(const std::string& path, const ReplayOptions& options, std::string& error,
                                            bool checked = false);
std::unique_ptr<PenSource> make_replay_source(Recording recording, ReplayPace pace,
                                              int max_samples_per_read = ReplayOptions{}.max_samples_per_read);

}  // namespace furrow::hal
