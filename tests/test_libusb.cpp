// The libusb backend's one decision that needs no device: the report descriptor length in an
// interface's HID class descriptor, as the real H1161 declares it (the length of its .hid.bin).
#include <string>
#include <vector>

#include "hal/libusb/libusb.hpp"
#include "tests/support/files.hpp"

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using furrow::hal::libusb::report_descriptor_length;

static void class_descriptor(void** state) {
  (void)state;
  const size_t real = furrow_test::read_bytes(std::string(FURROW_SHARED_DATA) + "/hid/Huion_H1161__0003:256C:006D.0008.hid.bin").size();
  const uint8_t lo = uint8_t(real & 0xff), hi = uint8_t(real >> 8);
  // HID 1.11 class descriptor: bLength 9, 0x21, bcdHID 1.11, country 0, one descriptor: 0x22 + length.
  const std::vector<uint8_t> hid{9, 0x21, 0x11, 0x01, 0x00, 0x01, 0x22, lo, hi};
  assert_int_equal(report_descriptor_length(hid), real);
  // After another class-specific descriptor, and with a physical descriptor listed first.
  std::vector<uint8_t> two{3, 0x24, 0x00, 12, 0x21, 0x11, 0x01, 0x00, 0x02, 0x23, 0x10, 0x00, 0x22, lo, hi};
  assert_int_equal(report_descriptor_length(two), real);
  // Truncated or absent: 0, never a read past the end.
  for (size_t n = 0; n < hid.size(); ++n)
    assert_int_equal(report_descriptor_length(std::vector<uint8_t>(hid.begin(), hid.begin() + long(n))), 0);
  assert_int_equal(report_descriptor_length(std::vector<uint8_t>{0, 0x21}), 0);
  assert_int_equal(report_descriptor_length(std::vector<uint8_t>{9, 0x21, 0x11, 0x01, 0x00, 0x00, 0x22, lo, hi}), 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(class_descriptor)};
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
