# Opening pen sources: the spec parser, backend dispatch, processing, device listing, imports.
add_library(furrow_hal_input STATIC input.cpp)
target_include_directories(furrow_hal_input PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(furrow_hal_input
  PUBLIC furrow_hal_process furrow_hal_import furrow_hal_tablets furrow_hal_evdev furrow_hal_hidapi furrow_hal_libusb
         furrow_hal_replay
  PRIVATE furrow_files furrow_warnings)
