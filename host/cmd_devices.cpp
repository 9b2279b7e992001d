// furrow devices: the pen tablets every backend can see, and the --input spec that reads each.

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "hal/evdev/evdev.hpp"
#include "hal/hal.hpp"
#include "hal/hidapi/hidapi.hpp"
#include "hal/input/input.hpp"
#include "hal/libusb/libusb.hpp"
#include "hal/tablets/tablets.hpp"
#include "host/commands.hpp"

namespace furrow::host {

namespace {

struct DevicesOptions {
  std::string input;
  bool known = false;
};

std::string usb_id(uint16_t vendor, uint16_t product, bool any) {
  char b[16];
  std::snprintf(b, sizeof b, "%04x:%04x", vendor, product);
  return any ? std::string(b, 5) + "*" : std::string(b);
}

// The tablets files' tablets, and how each backend would read them.
void list_known() {
  const hal::tablets::Database& db = hal::input::known_tablets();
  std::printf("known tablets (%s):\n", hal::tablets::default_directory().c_str());
  for (const hal::tablets::Tablet& t : db.tablets()) {
    std::printf("  %-9s %s\n", usb_id(t.vendor, t.product, t.any_product).c_str(), t.name.c_str());
    if (!db.modes(t).empty()) std::printf("            modes: %s\n", hal::tablets::describe_modes(db, t).c_str());
  }
  std::printf("libusb switches a tablet into the first mode it answers to. hidapi reads it as its kernel driver\n"
              "presents it (hid-uclogic switches UC-Logic tablets itself); under hid-generic it switches through\n"
              "hid_get_indexed_string, which hidapi's hidraw build does not have. evdev reads what the kernel presents.\n");
}

void run_devices(const DevicesOptions& o) {
  if (o.known) return list_known();
  if (!o.input.empty()) {
    std::string error;
    auto source = hal::input::open_source(o.input, hal::input::DeviceOptions{}, hal::ReplayOptions{}, error);
    if (!source) throw CommandError(error);
    const hal::PenDeviceInfo& i = source->info();
    std::printf("%s: %s, x %d..%d, y %d..%d, pressure %d..%d, tilt %d..%d\n", o.input.c_str(),
                i.name.empty() ? "(waiting for a tablet)" : i.name.c_str(), i.x.min, i.x.max, i.y.min, i.y.max,
                i.pressure.min, i.pressure.max, i.tilt_x.min, i.tilt_x.max);
    if (!source->error().empty()) std::printf("  %s\n", source->error().c_str());
    return;
  }
  std::printf("backends: evdev %s, hidapi %s, libusb %s\n", hal::evdev::evdev_available() ? "built" : "not built",
              hal::hidapi::available() ? "built" : "not built", hal::libusb::available() ? "built" : "not built");
  std::vector<std::string> problems;
  const auto devices = hal::input::list_devices(problems);
  if (devices.empty()) std::printf("no pen tablet found\n");
  // 'auto' takes the first: evdev before hidapi before libusb, the order listed.
  bool first = true;
  for (const auto& d : devices) {
    std::printf("%s %-7s %-32s %s  [%s]\n", first ? "*" : " ", d.backend.c_str(), d.spec.c_str(), d.name.c_str(),
                d.detail.c_str());
    if (!d.mode.empty()) std::printf("          mode: %s\n", d.mode.c_str());
    first = false;
  }
  if (!devices.empty()) std::printf("(* the one --input auto reads)\n");
  for (const std::string& p : problems) std::printf("note: %s\n", p.c_str());
}

}  // namespace

void add_devices_command(CLI::App& app) {
  auto options = std::make_shared<DevicesOptions>();
  CLI::App* cmd = app.add_subcommand(
      "devices", "List the pen tablets the evdev, hidapi and libusb backends can see, with the --input spec for each.");
  cmd->add_option("--input", options->input, std::string("Open this source and describe it instead: ") + hal::input::source_spec_help)
      ->type_name("SPEC");
  cmd->add_flag("--known", options->known,
                "List the tablets the tablets files know instead (data/tablets), and the vendor mode each backend "
                "would switch them into");
  cmd->callback([options] { run_devices(*options); });
}

}  // namespace furrow::host
