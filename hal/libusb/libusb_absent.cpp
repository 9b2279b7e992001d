// Built instead of libusb.cpp when libusb-1.0 was not found at configure time.
#include "hal/libusb/libusb.hpp"

namespace furrow::hal::libusb {

bool available() { return false; }

std::vector<Candidate> find_tablets(uint16_t, uint16_t, const Options&, std::string& error) {
  error = "the libusb backend was not built (libusb-1.0 not found at configure time)";
  return {};
}

std::unique_ptr<PenSource> open_source(uint16_t, uint16_t, const Options&, std::string& error) {
  error = "libusb: the backend was not built (libusb-1.0 not found at configure time)";
  return nullptr;
}

}  // namespace furrow::hal::libusb
