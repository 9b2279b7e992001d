// furrow: the kiosk program and its tools, one subcommand each (see host/commands.hpp).

#include <CLI/CLI.hpp>
#include <malloc.h>

#include <iostream>
#include <new>
#include <string>

#include "files/files.hpp"
#include "host/commands.hpp"

namespace {

std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

// CLI11 prints usage errors over two lines; keep every error to one.
int usage_failure(const CLI::App& app, const CLI::ParseError& e) {
  std::string where = "furrow";
  const CLI::App* deepest = &app;
  for (;;) {
    const auto selected = deepest->get_subcommands();
    if (selected.empty()) break;
    deepest = selected.front();
    where += " " + deepest->get_name();
  }
  std::string message = e.what();
  // CLI11 checks required options before it complains about what it could not use, so
  // "furrow render --bogus" would only say --model is required.
  if (deepest->remaining_size() > 0) {
    const std::string first = deepest->remaining().front();
    if (first.rfind("-", 0) == 0) {
      message = "unknown option " + first;
    } else if (deepest == &app) {
      message = "unknown subcommand " + first;
    } else {
      message = "unexpected argument " + first;
    }
  }
  std::cerr << "furrow: " << one_line(message) << " (see '" << where << " --help')" << std::endl;
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  // A signal that ends a command mid-write leaves no temporary file behind.
  furrow::files::remove_temporaries_on_signals();
  // Frame-sized buffers come and go (a turned view's small canvas, a PNG's rows): each is mapped
  // on its own and given back when freed. glibc would otherwise raise its threshold to the
  // largest block freed, after which such buffers stay in its heap for good.
  mallopt(M_MMAP_THRESHOLD, 256 * 1024);
  CLI::App app{
      "Furrow: a pen-tablet drawing kiosk. Visitors paint on a 3D object; strokes and fractal curves\n"
      "are laid onto its surface as hatching.",
      "furrow"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("furrow ") + FURROW_VERSION);
  app.footer("Run 'furrow SUBCOMMAND --help' for the options of each subcommand.");

  // One line per subcommand; each lives in host/cmd_NAME.cpp.
  furrow::host::add_kiosk_command(app);
  furrow::host::add_render_command(app);
  furrow::host::add_decode_command(app);
  furrow::host::add_import_command(app);
  furrow::host::add_record_command(app);
  furrow::host::add_devices_command(app);
  furrow::host::add_volume_command(app);
  furrow::host::add_hatch_command(app);
  furrow::host::add_motif_command(app);
  furrow::host::add_calibrate_command(app);
  furrow::host::add_gallery_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);  // --help, --version
    return usage_failure(app, e);
  } catch (const furrow::host::CommandError& e) {
    std::cerr << "furrow: " << one_line(e.what()) << std::endl;
    return e.code;
  } catch (const std::bad_alloc&) {
    std::cerr << "furrow: out of memory" << std::endl;
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "furrow: " << one_line(e.what()) << std::endl;
    return 1;
  }
  return 0;
}
