// libFuzzer: the HID report-descriptor parser and the pen field map.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hal/hid/hid.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace furrow::hal::hid;
  ReportDescriptor d;
  std::string error;
  if (!parse_descriptor({data, size}, d, error)) return 0;
  std::vector<PenReportLayout> pens;
  if (!find_pen_reports(d, pens, error)) return 0;
  for (const PenReportLayout& l : pens) (void)pen_device_info(l, "fuzz");
  return 0;
}
