// furrow import: evemu, hid-recorder or libinput record files converted to the project's format.

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include <fcntl.h>
#include <unistd.h>

#include "hal/import/import.hpp"
#include "hal/input/input.hpp"
#include "hal/replay/replay.hpp"
#include "host/commands.hpp"
#include "host/recording_files.hpp"

namespace furrow::host {

namespace {

struct ImportCommandOptions {
  std::string input, output, description;
  std::string format = "fpen";
};

}  // namespace

// Writes `text` to PATH through a temporary file and a rename, so PATH is never half-written.
void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp-" + std::to_string(getpid());
  const int fd = open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw CommandError(path + ": cannot write (" + std::string(std::strerror(errno)) + ")");
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      close(fd);
      unlink(tmp.c_str());
      throw CommandError(path + ": write failed (disk full?)");
    }
    done += size_t(n);
  }
  if (fsync(fd) != 0 || close(fd) != 0 || rename(tmp.c_str(), path.c_str()) != 0) {
    unlink(tmp.c_str());
    throw CommandError(path + ": cannot finish writing");
  }
}

void write_recording(const hal::Recording& r, const std::string& path, const std::string& format) {
  std::string error;
  if (format == "evemu") {
    write_file_atomically(path, hal::import::format_evemu(r));
    return;
  }
  hal::RecordingWriter w;
  if (!w.open(path, r.info, error)) throw CommandError(error);
  for (const hal::PenSample& s : r.samples)
    if (!w.write(s)) break;
  if (!w.close(error)) throw CommandError(error);
}

namespace {

void run_import(const ImportCommandOptions& o) {
  hal::import::ImportOptions io;
  io.description_path = o.description;
  io.tablets = &hal::input::known_tablets();
  hal::import::Imported im;
  std::string error;
  if (!hal::import::import_file(o.input, io, im, error)) throw CommandError(error);
  write_recording(im.recording, o.output, o.format);
  std::printf("%s: %zu samples from %lld frames (%s) written to %s\n", o.input.c_str(), im.recording.samples.size(),
              static_cast<long long>(im.frames), hal::import::format_name(im.format), o.output.c_str());
  for (const std::string& n : im.notes) std::printf("note: %s\n", n.c_str());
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
  cmd->add_option("--desc", options->description, "evemu device description for an events file without one")->type_name("FILE");
  cmd->callback([options] { run_import(*options); });
}

}  // namespace furrow::host
