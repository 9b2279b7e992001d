# hidapi backend: pen tablets through hidraw (when hidapi-hidraw is found).
furrow_pen_backend(furrow_hal_hidapi FOUND HIDAPI_FOUND PACKAGE PkgConfig::HIDAPI
  SOURCES hidapi.cpp ABSENT hidapi_absent.cpp LINKS furrow_hal_hid
  MISSING "hidapi-hidraw not found: the hidapi pen backend is left out")
