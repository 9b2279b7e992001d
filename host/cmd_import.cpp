// furrow import: evemu, hid-recorder or libinput record files converted to the project's format.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <string>

#include "files/files.hpp"
#include "hal/import/import.hpp"
#include "hal/input/input.hpp"
#include "hal/replay/replay.hpp"
#include "host/commands.hpp"
#include "host/recordings.hpp"

namespace furrow::host {

namespace {

struct ImportCommandOptions {
  std::string input, output;
  ImportFiles files;
  std::string format = "fpen";
};

}  // namespace

namespace {

void run_import(const ImportCommandOptions& o) {
  std::string error;
  if (!files::check_outputs({o.input, o.files.description, o.files.strings, o.files.facts}, {o.output}, error)) throw CommandError(error);
  const hal::import::Imported im = import_recording(o.input, o.files);
  write_recording(im.recording, o.output, o.format);
  std::printf("%s: %zu samples from %lld frames (%s) written to %s\n", o.input.c_str(), im.recording.samples.size(),
              static_cast<long long>(im.frames), hal::import::format_name(im.format), o.output.c_str());
  for (const std::string& n : im.notes) std::printf("note: %s\n", n.c_str());
  if (!im.recording.pad_events.empty())
    std::printf("note: %zu pad events (the tablet's frame controls) not written: a pen recording holds pen samples only\n",
                im.recording.pad_events.size());
}

}  // namespace

void add_import_command(CLI::App& app) {
  auto options = std::make_shared<ImportCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "import", "Convert an evemu-record, hid-recorder or libinput record file into a Furrow pen recording (.fpen).");
  cmd->add_option("input", options->input, "The recording; its format is read from the content")->type_name("IN")->required();
  cmd->add_option("-o,--output", options->output, "File to write (replaced atomically)")->type_name("OUT")->required();
  cmd->add_option("--format", options->format, "fpen (default) or evemu")
      ->check(CLI::IsMember({"fpen", "evemu"}))
      ->capture_default_str();
  add_import_file_options(cmd, options->files);
  cmd->callback([options] { run_import(*options); });
}

}  // namespace furrow::host
