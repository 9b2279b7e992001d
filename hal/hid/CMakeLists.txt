# HID report descriptors and reports: pure code, always built.
add_library(furrow_hal_hid STATIC hid.cpp pad.cpp rules.cpp reconnect.cpp)
target_include_directories(furrow_hal_hid PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(furrow_hal_hid PUBLIC furrow_hal PRIVATE furrow_warnings)
