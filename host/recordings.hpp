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

namespace CLI { class App; }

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

// The files that go with a recording to import, each "" for the one beside it (if any): an
// evemu description, and a hid-recorder tablet's string descriptors and facts for its vendor mode.
struct ImportFiles {
  std::string description, strings, facts;
};
// --desc, --strings and --facts, defined once for the subcommands that import.
void add_import_file_options(CLI::App* cmd, ImportFiles& files);

// An evemu, hid-recorder or libinput record file, imported with the known tablets' facts.
hal::import::Imported import_recording(const std::string& path, const ImportFiles& files);

// format "fpen" (the project's, through RecordingWriter) or "evemu"; never half-written.
void write_recording(const hal::Recording& r, const std::string& path, const std::string& format);
// The .fpen half of write_recording, for callers that go on after a failure: false with
// `error` "PATH: problem", and nothing left behind.
bool write_fpen(const hal::Recording& r, const std::string& path, std::string& error);

}  // namespace furrow::host
