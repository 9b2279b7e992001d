// Pen recordings as the subcommands use them: the demo bundled into the program, .fpen files
// read and replayed, and recordings written in the project's format or as evemu text.
// Failures throw CommandError naming the file.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "hal/hal.hpp"
#include "hal/import/import.hpp"
#include "hal/replay/replay.hpp"

namespace furrow::host {

// The recording bundled into the program (data/demo.fpen); empty when the build had none.
std::string_view embedded_demo_text();
hal::Recording embedded_demo();
// A .fpen file; throws "PATH:LINE: problem".
hal::Recording load_recording_file(const std::string& path);
std::unique_ptr<hal::PenSource> open_embedded_demo(const hal::ReplayOptions& options);
// A .fpen file checked whole, then read as it plays (memory does not grow with its length).
std::unique_ptr<hal::PenSource> open_recording(const std::string& path, const hal::ReplayOptions& options,
                                               bool checked = false);
// Checks a .fpen file whole, as open_recording does (then give it checked = true).
void check_recording_file(const std::string& path);

// An evemu, hid-recorder or libinput record file (with an evemu description file, or "" to
// look for one beside it), imported with the known tablets' facts.
hal::import::Imported import_recording(const std::string& path, const std::string& description);

// format "fpen" (the project's, through RecordingWriter) or "evemu"; never half-written.
void write_recording(const hal::Recording& r, const std::string& path, const std::string& format);

}  // namespace furrow::host
