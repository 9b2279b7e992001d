// furrow record: pen samples from a tablet (or any pen source) into a recording.

#include <CLI/CLI.hpp>

#include <poll.h>

#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "files/files.hpp"
#include "hal/hal.hpp"
#include "hal/input/input.hpp"
#include "hal/replay/replay.hpp"
#include "hal/settings/settings.hpp"
#include "host/commands.hpp"
#include "host/pen_options.hpp"
#include "host/platform.hpp"
#include "host/recordings.hpp"

namespace furrow::host {

namespace {

struct RecordOptions {
  std::string input = "auto";
  std::string output;
  std::string format = "fpen";
  double seconds = 0;
  bool grab = false;
  bool detach = false;
  std::map<std::string, std::string> pen_settings;  // --pressure-curve and the rest, by key
};

void run_record(const RecordOptions& o) {
  std::string error;
  // The output is checked before anything is recorded: a visitor's samples must have a place.
  hal::input::SourceSpec spec;
  if (!hal::input::parse_source_spec(o.input, spec, error)) throw CommandError("--input: " + error, 2);
  const std::vector<std::string> inputs = spec.kind == hal::input::SourceKind::replay ? std::vector<std::string>{spec.path}
                                                                                     : std::vector<std::string>{};
  if (!files::check_outputs(inputs, {o.output}, error)) throw CommandError(error);
  hal::settings::PenSettings pen_settings;
  if (!hal::settings::from_options(o.pen_settings, pen_settings, error)) throw CommandError(error, 2);  // a malformed option value
  hal::input::DeviceOptions d;
  d.grab = o.grab;
  d.detach_kernel_driver = o.detach;
  d.processing.tip_on = d.processing.tip_off = 0;  // record the tablet's own tip unless asked
  std::unique_ptr<hal::PenSource> source = hal::settings::open_source(o.input, pen_settings, d, hal::ReplayOptions{}, error);
  if (!source) throw CommandError(error);

  install_quit_signal_handlers();

  // .fpen is written as the samples come, so an interrupted recording keeps them; evemu is
  // written at the end, once the device description is final.
  hal::RecordingWriter writer;
  hal::Recording kept;
  bool writer_open = false;
  int64_t count = 0;
  const int64_t start = monotonic_us();
  const int64_t end = o.seconds > 0 ? start + int64_t(o.seconds * 1e6) : INT64_MAX;
  std::vector<hal::PenSample> samples;
  hal::SourceState last_state = hal::SourceState::active;
  std::fprintf(stderr, "furrow record: reading %s (%s); Ctrl-C stops\n", o.input.c_str(), source->info().name.c_str());
  while (!quit_requested() && monotonic_us() < end) {
    samples.clear();
    const hal::SourceState st = source->read(samples, monotonic_us());
    if (!samples.empty() && o.format == "fpen" && !writer_open) {
      if (!writer.open(o.output, source->info(), error)) throw CommandError(error);
      writer_open = true;
    }
    for (const hal::PenSample& s : samples) {
      if (o.format == "fpen") {
        if (!writer.write(s)) throw CommandError(o.output + ": " + writer.error());
      } else {
        kept.samples.push_back(s);
      }
      ++count;
    }
    if (st != last_state && st == hal::SourceState::disconnected)
      std::fprintf(stderr, "furrow record: %s\n", source->error().c_str());
    last_state = st;
    if (st == hal::SourceState::finished) break;
    if (st == hal::SourceState::failed) throw CommandError(source->error());
    pollfd p{source->poll_fd(), POLLIN, 0};
    if (p.fd >= 0) poll(&p, 1, 20);
    else poll(nullptr, 0, 4);
  }
  if (o.format == "fpen") {
    if (!writer_open && !writer.open(o.output, source->info(), error)) throw CommandError(error);
    if (!writer.close(error)) throw CommandError(error);
  } else {
    kept.info = source->info();
    write_recording(kept, o.output, "evemu");
  }
  std::printf("%lld samples written to %s\n", static_cast<long long>(count), o.output.c_str());
}

}  // namespace

void add_record_command(CLI::App& app) {
  auto options = std::make_shared<RecordOptions>();
  CLI::App* cmd = app.add_subcommand("record", "Record pen samples from a tablet (or any pen source) into a recording.");
  cmd->add_option("--input", options->input, std::string("Pen source: ") + hal::input::source_spec_help)
      ->type_name("SPEC")
      ->capture_default_str();
  cmd->add_option("-o,--output", options->output, "File to write")->type_name("FILE")->required();
  cmd->add_option("--format", options->format, "fpen (default, written as it comes) or evemu")
      ->check(CLI::IsMember({"fpen", "evemu"}))
      ->capture_default_str();
  cmd->add_option("--seconds", options->seconds, "Stop after this long (default: at Ctrl-C or the end of a replay)")
      ->check(CLI::Range(0.0, 1e7));
  cmd->add_flag("--grab", options->grab, "evdev: take the tablet exclusively while recording");
  cmd->add_flag("--detach", options->detach, "libusb: detach the tablet's kernel driver");
  // The pen settings, applied to what is recorded (none by default: the tablet as it reports).
  add_pen_setting_options(cmd, options->pen_settings);
  cmd->callback([options] { run_record(*options); });
}

}  // namespace furrow::host
