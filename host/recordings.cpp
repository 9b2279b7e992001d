#include "host/recordings.hpp"

#include <CLI/CLI.hpp>

#include "files/files.hpp"
#include "hal/import/import.hpp"
#include "hal/input/input.hpp"
#include "host/commands.hpp"

namespace furrow::host {

// Defined in the generated embedded_demo.cpp.
extern const unsigned char embedded_demo_bytes[];
extern const size_t embedded_demo_size;

std::string_view embedded_demo_text() {
  return {reinterpret_cast<const char*>(embedded_demo_bytes), embedded_demo_size};
}

hal::Recording embedded_demo() {
  const std::string_view text = embedded_demo_text();
  if (text.empty()) throw CommandError("this build has no embedded demo recording (data/demo.fpen was missing)");
  hal::Recording rec;
  std::string error;
  if (!hal::parse_recording(text, rec, error)) throw CommandError("embedded demo recording:" + error);
  return rec;
}

hal::Recording load_recording_file(const std::string& path) {
  hal::Recording rec;
  std::string error;
  if (!hal::load_recording(path, rec, error)) throw CommandError(error.empty() ? path + ": unreadable recording" : error);
  return rec;
}

std::unique_ptr<hal::PenSource> open_embedded_demo(const hal::ReplayOptions& options) {
  return hal::make_replay_source(embedded_demo(), options);
}

std::unique_ptr<hal::PenSource> open_recording(const std::string& path, const hal::ReplayOptions& options,
                                               bool checked) {
  std::string error;
  std::unique_ptr<hal::PenSource> source = hal::open_replay_file(path, options, error, checked);
  if (!source) throw CommandError(error);
  return source;
}

void add_import_file_options(CLI::App* cmd, ImportFiles& files) {
  cmd->add_option("--desc", files.description,
                  "evemu device description for an events file without one (default: the one .desc beside it)")
      ->type_name("FILE");
  cmd->add_option("--strings", files.strings,
                  "hid-recorder: the tablet's string descriptors, \"S INDEX BYTES\" lines in hex, for its vendor mode "
                  "(default: the probe.txt beside it)")
      ->type_name("FILE");
  cmd->add_option("--facts", files.facts,
                  "hid-recorder: the tablet's facts (DIGImend tablet.yml) when there are no string descriptors "
                  "(default: the tablet.yml beside it)")
      ->type_name("FILE");
}

hal::import::Imported import_recording(const std::string& path, const ImportFiles& files) {
  hal::import::ImportOptions options;
  options.description_path = files.description;
  options.strings_path = files.strings;
  options.facts_path = files.facts;
  options.tablets = &hal::input::known_tablets();
  hal::import::Imported imported;
  std::string error;
  if (!hal::import::import_file(path, options, imported, error)) throw CommandError(error);
  return imported;
}

void check_recording_file(const std::string& path) {
  hal::PenDeviceInfo info;
  uint64_t samples = 0;
  std::string error;
  if (!hal::validate_recording_file(path, info, samples, error)) throw CommandError(error);
}

void write_recording(const hal::Recording& r, const std::string& path, const std::string& format) {
  std::string error;
  if (format == "evemu") {
    if (!files::write_file_atomically(path, hal::import::format_evemu(r), error)) throw CommandError(error);
    return;
  }
  if (!write_fpen(r, path, error)) throw CommandError(error);
}

bool write_fpen(const hal::Recording& r, const std::string& path, std::string& error) {
  hal::RecordingWriter w;
  if (!w.open(path, r.info, error, hal::RecordingWriter::OnFailure::write_nothing)) return false;
  for (const hal::PenSample& s : r.samples)
    if (!w.write(s)) break;
  return w.close(error);
}

}  // namespace furrow::host
