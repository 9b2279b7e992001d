# libusb backend: tablets without a kernel driver (when libusb-1.0 is found).
furrow_pen_backend(furrow_hal_libusb FOUND LIBUSB_FOUND PACKAGE PkgConfig::LIBUSB
  SOURCES libusb.cpp ABSENT libusb_absent.cpp COMMON libusb_common.cpp LINKS furrow_hal_hid furrow_hal_tablets
  MISSING "libusb-1.0 not found: the libusb pen backend is left out")
