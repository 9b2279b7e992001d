// Built instead of evdev_device.cpp when libevdev was not found at configure time.
#include "hal/evdev/evdev.hpp"

namespace furrow::hal::evdev {

bool evdev_available() { return false; }

std::vector<EvdevCandidate> find_evdev_tablets(const EvdevOptions&, std::string& error) {
  error = "the evdev backend was not built (libevdev not found at configure time)";
  return {};
}

std::unique_ptr<PenSource> open_evdev_source(const std::string&, const EvdevOptions&, std::string& error) {
  error = "evdev: the backend was not built (libevdev not found at configure time)";
  return nullptr;
}

}  // namespace furrow::hal::evdev
