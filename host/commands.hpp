// The furrow command line: one program, one file per subcommand.
//
// Each subcommand file defines an add_*_command that registers its CLI11 subcommand (with its
// own --help text) and the callback that runs it. A callback reports failure by throwing
// CommandError with a one-line message naming the input and the problem; main() prints it as
// "furrow: MESSAGE" and exits with the error's code.
#pragma once

#include <stdexcept>
#include <string>

namespace CLI { class App; }

namespace furrow::host {

struct CommandError : std::runtime_error {
  explicit CommandError(const std::string& message, int exit_code = 1)
      : std::runtime_error(message), code(exit_code) {}
  int code;
};

void add_kiosk_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_decode_command(CLI::App& app);
void add_import_command(CLI::App& app);
void add_record_command(CLI::App& app);
void add_devices_command(CLI::App& app);
void add_volume_command(CLI::App& app);
void add_hatch_command(CLI::App& app);
void add_motif_command(CLI::App& app);
void add_calibrate_command(CLI::App& app);
void add_gallery_command(CLI::App& app);

}  // namespace furrow::host
