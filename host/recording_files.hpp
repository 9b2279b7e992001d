// Writing pen recordings from the command line (furrow import, furrow record).
#pragma once

#include <string>

#include "hal/replay/replay.hpp"

namespace furrow::host {

// Writes `text` to `path` through a temporary file and a rename: never a half-written file.
// Throws CommandError.
void write_file_atomically(const std::string& path, const std::string& text);
// format "fpen" (the project's, through RecordingWriter) or "evemu". Throws CommandError.
void write_recording(const hal::Recording& r, const std::string& path, const std::string& format);

}  // namespace furrow::host
