// The hidapi backend (hidapi-hidraw): pen tablets through /dev/hidraw*, found by USB VID:PID, by
// the Digitizer usage page or as tablets the tablets files know. hidapi 0.13 has no call for the
// report descriptor, so it is read from sysfs (/sys/class/hidraw/hidrawN/device/report_descriptor)
// and decoded by hal/hid. A tablet with a vendor mode is switched through hid_get_indexed_string
// when only the generic HID driver has it (a vendor kernel driver, hid-uclogic, has switched it
// already and shows its own descriptor); hidapi's hidraw build cannot read string descriptors,
// so there the tablet keeps the mode it is in (fixed templates still apply).
// Reports are read from the hidraw node without blocking, and poll_fd() is that node; an unplugged
// tablet ends the stroke with a pen-up and is looked for again once a second
// (hid::ReconnectingSource).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hal/hal.hpp"
#include "hal/tablets/tablets.hpp"

namespace furrow::hal::hidapi {

struct Options {
  const tablets::Database* tablets = nullptr;  // names and vendor modes
};

struct Candidate {
  std::string path;  // /dev/hidrawN
  uint16_t vendor = 0, product = 0;
  std::string name;
  std::string driver;  // the kernel driver bound to the interface ("hid-generic", "uclogic"), or ""
  std::string mode;    // how its reports are read: the kernel driver's view, a vendor mode, its own
};

// Whether the backend was built (hidapi-hidraw found at configure time).
bool available();
// HID interfaces with a pen: the given VID:PID (0:0 for any) whose report descriptor has pen fields.
std::vector<Candidate> find_tablets(uint16_t vendor, uint16_t product, const Options& options, std::string& error);
std::unique_ptr<PenSource> open_source(uint16_t vendor, uint16_t product, const Options& options, std::string& error);

// Where sysfs keeps the report descriptor of a hidraw node ("/dev/hidraw3" -> ".../hidraw3/...").
std::string sysfs_descriptor_path(const std::string& hidraw_path);

}  // namespace furrow::hal::hidapi
