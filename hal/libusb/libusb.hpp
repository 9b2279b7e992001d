// The libusb backend, for tablets without a kernel driver (or with one it is asked to detach):
// find the device, claim its HID interface, fetch the report descriptor with GET_DESCRIPTOR,
// apply the tablets file's mode switch (read a string descriptor, fill a descriptor template),
// and read the interrupt IN endpoint asynchronously. Decoding is hal/hid's.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "hal/hal.hpp"
#include "hal/tablets/tablets.hpp"

namespace furrow::hal::libusb {

struct Options {
  bool detach_kernel_driver = false;
  const tablets::Database* tablets = nullptr;  // names and mode switches
};

struct Candidate {
  uint16_t vendor = 0, product = 0;
  uint8_t bus = 0, address = 0;
  std::string name;  // from the tablets files, else empty
  std::string mode;  // the vendor modes it would be switched into, tried in order
};

// Whether the backend was built (libusb-1.0 found at configure time).
bool available();
// USB devices with a HID interface: the given VID:PID, or (0:0) the ones the tablets files know.
std::vector<Candidate> find_tablets(uint16_t vendor, uint16_t product, const Options& options, std::string& error);
std::unique_ptr<PenSource> open_source(uint16_t vendor, uint16_t product, const Options& options, std::string& error);

// The report descriptor length a HID class descriptor (type 0x21, in an interface's extra
// bytes) announces; 0 when there is none.
uint16_t report_descriptor_length(std::span<const uint8_t> interface_extra);

}  // namespace furrow::hal::libusb
