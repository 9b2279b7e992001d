// Built instead of hidapi.cpp when hidapi-hidraw was not found at configure time.
#include "hal/hidapi/hidapi.hpp"

namespace furrow::hal::hidapi {

bool available() { return false; }

std::vector<Candidate> find_tablets(uint16_t, uint16_t, const Options&, std::string& error) {
  error = "the hidapi backend was not built (hidapi-hidraw not found at configure time)";
  return {};
}

std::unique_ptr<PenSource> open_source(uint16_t, uint16_t, const Options&, std::string& error) {
  error = "hidapi: the backend was not built (hidapi-hidraw not found at configure time)";
  return nullptr;
}

std::string sysfs_descriptor_path(const std::string& hidraw_path) {
  const size_t slash = hidraw_path.rfind('/');
  return "/sys/class/hidraw/" + hidraw_path.substr(slash == std::string::npos ? 0 : slash + 1) + "/device/report_descriptor";
}

}  // namespace furrow::hal::hidapi
