# Pen settings from the kiosk's configuration file and the command line. The file is INI, read
# with inih (Debian: libinih-dev).
pkg_check_modules(INIH IMPORTED_TARGET inih)
if(NOT INIH_FOUND)
  message(FATAL_ERROR "furrow: inih not found (Debian: apt-get install libinih-dev; tools/furrow-dev install)")
endif()
add_library(furrow_hal_settings STATIC settings.cpp)
target_include_directories(furrow_hal_settings PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(furrow_hal_settings PUBLIC furrow_hal_input furrow_hal_process furrow_calib PRIVATE furrow_files PkgConfig::INIH furrow_warnings)
