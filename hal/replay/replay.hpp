// The Furrow pen recording (.fpen): a versioned, line-oriented text format, documented in
// docs/RECORDING.md. The replay backend plays it; the recorder writes it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hal/hal.hpp"

namespace furrow::hal {

inline constexpr int recording_version = 1;

struct Recording {
  PenDeviceInfo info;
  std::vector<PenSample> samples;
};

// Parses a whole recording. On error returns false and sets `error` to "LINE: problem"
// (the caller prefixes the file name).
bool parse_recording(std::string_view text, Recording& out, std::string& error);
// Reads and parses a file; errors are "PATH:LINE: problem" or "PATH: problem".
bool load_recording(const std::string& path, Recording& out, std::string& error);

// Writes the header on construction and one line per sample; flushes each line so an
// interrupted recording keeps every sample written so far.
class RecordingWriter {
 public:
  // Writes to a temporary file beside `path`; close() renames it into place.
  bool open(const std::string& path, const PenDeviceInfo& info, std::string& error);
  bool write(const PenSample& s);
  bool close(std::string& error);
  ~RecordingWriter();
 private:
  std::string path_, tmp_path_;
  void* file_ = nullptr;  // FILE*
};

std::string format_recording_header(const PenDeviceInfo& info);
std::string format_sample(const PenSample& s);

// A replay source over a parsed recording.
std::unique_ptr<PenSource> make_replay_source(Recording recording, ReplayPace pace);

}  // namespace furrow::hal
