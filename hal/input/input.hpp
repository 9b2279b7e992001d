// The device side of open_pen_source(): "evdev[:PATH]", "hidapi[:VID:PID]", "libusb[:VID:PID]"
// and "auto", each wrapped in the common pen processing with the tablets files' quirks; the
// listing behind `furrow devices`; and the community recording formats as replay material.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hal/hal.hpp"
#include "hal/process/process.hpp"
#include "hal/replay/replay.hpp"
#include "hal/tablets/tablets.hpp"

namespace furrow::hal::input {

struct DeviceOptions {
  bool grab = false;                  // evdev: EVIOCGRAB, the kiosk alone gets the pen
  bool detach_kernel_driver = false;  // libusb: take the tablet from its kernel driver
  process::ProcessOptions processing; // quirks from the tablets files are added to these
  // Timeouts the user chose (configuration, command line): these beat the tablets files.
  std::optional<int64_t> stuck_tip_timeout_us, proximity_timeout_us;
};

// Known tablets from tablets::default_directory(), read once. A broken file is reported once
// on stderr and the rest still load.
const tablets::Database& known_tablets();

// A spec that names a device backend; false for replay specs and files.
bool is_device_spec(const std::string& spec);
// nullptr and a one-line `error` on failure. "auto" never fails for want of a tablet: it
// returns a source that stays `disconnected` and looks again once a second.
std::unique_ptr<PenSource> open_device(const std::string& spec, const DeviceOptions& options, std::string& error);

struct Device {
  std::string backend;  // "evdev", "hidapi", "libusb"
  std::string spec;     // what --input takes to read it
  std::string name;
  std::string detail;   // node, VID:PID, axis ranges
  std::string mode;     // how the reports are read: the kernel's view, a vendor mode, the device's own
};
// Every pen tablet the backends can see; `problems` collects why a backend saw nothing.
std::vector<Device> list_devices(std::vector<std::string>& problems);

// evemu, hid-recorder or libinput record content (whatever the file's name).
bool is_foreign_recording(const std::string& path);
// Imports one as a pen recording; notes (what was assumed) are appended to `notes` if given.
bool load_foreign_recording(const std::string& path, Recording& out, std::string& error,
                            std::vector<std::string>* notes = nullptr);

}  // namespace furrow::hal::input
