cmake_minimum_required(VERSION 3.25)
project(furrow VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(FURROW_WERROR "Treat warnings as errors" OFF)
option(FURROW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FURROW_BUILD_TESTS "Build the CMocka tests" ON)
option(FURROW_BUILD_BENCH "Build the benchmarks" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

add_library(furrow_warnings INTERFACE)
target_compile_options(furrow_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${FURROW_WERROR}>:-Werror>)

if(FURROW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)

# The portable core may not touch floating point: -mgeneral-regs-only turns any float into a
# compile error (GCC and clang on x86-64 and aarch64).
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-mgeneral-regs-only FURROW_HAVE_GENERAL_REGS_ONLY)
if(FURROW_HAVE_GENERAL_REGS_ONLY)
  set(FURROW_DEVICE_FLAGS -mgeneral-regs-only)
else()
  message(WARNING "compiler lacks -mgeneral-regs-only: device/ is built without the float ban")
endif()

# Optional pen-input libraries: a backend whose library is missing is left out, not a failed build.
pkg_check_modules(HIDAPI IMPORTED_TARGET hidapi-hidraw)
pkg_check_modules(LIBUSB IMPORTED_TARGET libusb-1.0)
pkg_check_modules(LIBEVDEV IMPORTED_TARGET libevdev)
foreach(dep HIDAPI LIBUSB LIBEVDEV)
  if(${dep}_FOUND)
    message(STATUS "furrow: ${dep} ${${dep}_VERSION} found")
  else()
    message(STATUS "furrow: ${dep} not found: its pen backend is left out")
  endif()
endforeach()

pkg_check_modules(SDL2 REQUIRED IMPORTED_TARGET sdl2)
# sd_notify: the kiosk tells systemd it is up and still turning (host/kiosk/watchdog.hpp).
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
find_package(PNG REQUIRED)
# PNG output compresses with libdeflate (fast at a given size); libpng reads pictures back (tests, tools).
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
find_package(CLI11 CONFIG REQUIRED)
find_package(Eigen3 3.3 NO_MODULE)

add_subdirectory(device)
add_subdirectory(files)
add_subdirectory(hal)
add_subdirectory(calib)
add_subdirectory(gesture)
add_subdirectory(scan)
add_subdirectory(host)
add_subdirectory(tools)
add_subdirectory(systemd)
add_subdirectory(packaging)

if(FURROW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FURROW_BUILD_BENCH)
  add_subdirectory(bench)
endif()
