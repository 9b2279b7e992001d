// furrow decode: a recording's pen samples as text, one line per input frame that carries pen state.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "hal/import/import.hpp"
#include "hal/input/input.hpp"
#include "hal/replay/replay.hpp"
#include "host/commands.hpp"
#include "host/recordings.hpp"

namespace furrow::host {

namespace {

struct DecodeOptions {
  std::string input;
  std::string description;
};

// P in proximity, T tip down, E eraser, 1 2 3 barrel buttons; "-" for none of them.
std::string flags_of(const hal::PenSample& s) {
  std::string f;
  if (s.in_proximity) f += 'P';
  if (s.tip_down) f += 'T';
  if (s.tool == hal::PenTool::eraser) f += 'E';
  if (s.buttons & hal::button_stylus) f += '1';
  if (s.buttons & hal::button_stylus2) f += '2';
  if (s.buttons & hal::button_stylus3) f += '3';
  return f.empty() ? "-" : f;
}

std::string range(const char* name, const hal::AxisRange& r, const char* per) {
  std::string s = std::string(name) + " " + std::to_string(r.min) + ".." + std::to_string(r.max);
  if (r.resolution) s += " (" + std::to_string(r.resolution) + per + ")";
  return s;
}

void print_header(const std::string& input, const char* format, const hal::PenDeviceInfo& i,
                  const std::vector<std::string>& notes) {
  std::printf("# furrow decode %s\n", input.c_str());
  std::printf("# format: %s\n", format);
  std::printf("# device: %s\n", i.name.c_str());
  std::printf("# %s, %s, %s, %s, %s\n", range("x", i.x, "/mm").c_str(), range("y", i.y, "/mm").c_str(),
              range("pressure", i.pressure, "").c_str(), range("tilt_x", i.tilt_x, "/deg").c_str(),
              range("tilt_y", i.tilt_y, "/deg").c_str());
  for (const std::string& n : notes) std::printf("# note: %s\n", n.c_str());
  std::printf("# flags: P in proximity, T tip down, E eraser, 1 2 3 barrel buttons, - none\n");
  std::printf("# t_us x y pressure tilt_x tilt_y flags\n");
}

void print_sample(const hal::PenSample& s) {
  std::printf("%lld %d %d %d %d %d %s\n", static_cast<long long>(s.t_us), s.x, s.y, s.pressure, s.tilt_x, s.tilt_y,
              flags_of(s).c_str());
}

// A .fpen file is checked whole, then printed as it is read again: memory stays that of one
// chunk however long the recording.
void decode_own_recording(const std::string& input) {
  hal::PenDeviceInfo info;
  uint64_t samples = 0;
  std::string error;
  if (!hal::validate_recording_file(input, info, samples, error))
    throw CommandError(input + ": not an evemu, hid-recorder, libinput record or .fpen recording (" + error + ")");
  hal::RecordingReader reader;
  if (!reader.open(input, error)) throw CommandError(error);
  print_header(input, "furrow pen recording", reader.info(), {});
  hal::PenSample s;
  while (reader.next(s)) print_sample(s);
  if (!reader.error().empty()) throw CommandError(reader.error());
  std::printf("# %llu samples from %llu frames\n", static_cast<unsigned long long>(samples),
              static_cast<unsigned long long>(samples));
}

void run_decode(const DecodeOptions& o) {
  if (!hal::input::is_foreign_recording(o.input)) {
    decode_own_recording(o.input);
  } else {
    const hal::import::Imported im = import_recording(o.input, o.description);
    print_header(o.input, hal::import::format_name(im.format), im.recording.info, im.notes);
    for (const hal::PenSample& s : im.recording.samples) print_sample(s);
    std::printf("# %zu samples from %lld frames", im.recording.samples.size(), static_cast<long long>(im.frames));
    if (im.dropped_frames) std::printf(", %lld cut by SYN_DROPPED", static_cast<long long>(im.dropped_frames));
    std::printf("\n");
  }
  if (std::fflush(stdout) != 0) throw CommandError("decode: cannot write the output");
}

}  // namespace

void add_decode_command(CLI::App& app) {
  auto options = std::make_shared<DecodeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "decode", "Print a pen recording's samples, one line per input frame that carries pen state: "
                "t_us x y pressure tilt_x tilt_y flags, in device units ('#' lines are comments).");
  cmd->add_option("input", options->input,
                  "evemu-record, hid-recorder, libinput record (YAML v1) or .fpen file; the format is read from the content")
      ->type_name("IN")
      ->required();
  cmd->add_option("--desc", options->description,
                  "evemu device description for an events file without one (default: the one .desc beside it)")
      ->type_name("FILE");
  cmd->footer(
      "flags: P in proximity, T tip down, E eraser, 1 2 3 barrel buttons, '-' none. A hid-recorder file whose\n"
      "descriptor has a pen but no reports prints no samples and exits 0; one without any pen field is an error.");
  cmd->callback([options] { run_decode(*options); });
}

}  // namespace furrow::host
