// Opening pen sources: the one parser of the source spec ("replay:FILE" or a bare path,
// "evdev[:PATH]", "hidapi[:VID:PID]", "libusb[:VID:PID]", "auto"), the backends it names (device
// backends wrapped in the common pen processing with the tablets files' quirks), the listing
// behind `furrow devices`, and the community recording formats as replay material.
#pragma once

#include <cstdint>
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

enum class SourceKind : uint8_t { replay, evdev, hidapi, libusb, automatic };

// A pen source spec, parsed. Syntax errors are found here, before anything is opened, so a
// caller can refuse a misspelt spec at once and wait only for a well-formed one's device.
struct SourceSpec {
  SourceKind kind = SourceKind::automatic;
  std::string text;                  // as given
  std::string path;                  // replay: the file; evdev: the node ("" = the first tablet)
  uint16_t vendor = 0, product = 0;  // hidapi, libusb: the USB ids (0:0 = the first known tablet)
  // A tablet, whose input never ends and which may be plugged in later; false for recordings.
  bool is_device() const { return kind != SourceKind::replay; }
};

// The accepted spec forms, for --help texts.
inline constexpr const char* source_spec_help =
    "replay:FILE or FILE (a .fpen recording), evdev[:PATH], hidapi[:VID:PID], libusb[:VID:PID], auto";

// False with one line "SPEC: problem" for a malformed spec. A bare word that is no backend's
// name is a file to replay ("bluetooth:x" is refused unless a file of that name exists).
bool parse_source_spec(const std::string& text, SourceSpec& out, std::string& error);

// Opens what the spec names: device backends with `device` (processing and quirks), recordings
// (.fpen, or evemu, hid-recorder and libinput record files told by content) with `replay`.
// nullptr and a one-line `error` on failure. "auto" never fails for want of a tablet: it
// returns a source that stays `disconnected` and looks again once a second.
std::unique_ptr<PenSource> open_source(const SourceSpec& spec, const DeviceOptions& device, const ReplayOptions& replay,
                                       std::string& error);
// parse_source_spec, then open_source.
std::unique_ptr<PenSource> open_source(const std::string& spec, const DeviceOptions& device, const ReplayOptions& replay,
                                       std::string& error);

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
