# evdev: the tablet state machine (pure, always built) and the libevdev backend (when found).
furrow_pen_backend(furrow_hal_evdev FOUND LIBEVDEV_FOUND PACKAGE PkgConfig::LIBEVDEV
  SOURCES evdev_device.cpp ABSENT evdev_absent.cpp COMMON evdev_tablet.cpp LINKS furrow_hal
  MISSING "libevdev not found: the evdev pen backend is left out (replay and imports still work)")
