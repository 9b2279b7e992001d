// Pure helpers of the libusb backend, built with or without libusb.
#include "hal/libusb/libusb.hpp"

namespace furrow::hal::libusb {

uint16_t report_descriptor_length(std::span<const uint8_t> extra) {
  size_t i = 0;
  while (i + 2 <= extra.size()) {
    const uint8_t len = extra[i];
    if (len < 2 || i + len > extra.size()) return 0;
    if (extra[i + 1] == 0x21 && len >= 9) {
      // bcdHID(2) bCountryCode bNumDescriptors, then (bDescriptorType wDescriptorLength) each.
      const uint8_t n = extra[i + 5];
      for (uint8_t k = 0; k < n && size_t(6 + 3 * k + 2) < len; ++k) {
        const size_t at = i + 6 + 3 * size_t(k);
        if (extra[at] == 0x22) return uint16_t(extra[at + 1] | extra[at + 2] << 8);
      }
      return 0;
    }
    i += len;
  }
  return 0;
}

}  // namespace furrow::hal::libusb
