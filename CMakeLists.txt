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
# Cross builds for other CPUs (cmake/toolchains/) need none of the host's libraries.
option(FURROW_PORTABLE_ONLY "Build only the portable core, its file readers and the programs that check them"
       ${CMAKE_CROSSCOMPILING})

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

add_library(furrow_warnings INTERFACE)
target_compile_options(furrow_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${FURROW_WERROR}>:-Werror>)

if(FURROW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# The portable core may not touch floating point: -mgeneral-regs-only turns any float into a
# compile error (GCC on x86-64, aarch64, 32-bit ARM and the Cortex-M, clang on x86-64 and
# aarch64). It is probed with the standard headers the core includes: on the 32-bit ARM
# hard-float ABI a header with inline float functions (<algorithm>, <cstdlib>) cannot be built
# with it, so the core leaves those out (tests/test_layering.cpp). Where the flag is missing
# (s390x), -msoft-float, when a program still links with it, keeps the FPU registers unused.
# Either way the float-free check (portable/) disassembles every device/ object.
include(CheckCXXSourceCompiles)
set(furrow_headers_probe
    "#include <compare>\n#include <cstddef>\n#include <cstdint>\n#include <cstring>\n#include <vector>\nint main() { return 0; }\n")
set(CMAKE_REQUIRED_FLAGS -mgeneral-regs-only)
check_cxx_source_compiles("${furrow_headers_probe}" FURROW_HAVE_GENERAL_REGS_ONLY)
set(CMAKE_REQUIRED_FLAGS -msoft-float)
check_cxx_source_compiles("${furrow_headers_probe}" FURROW_HAVE_SOFT_FLOAT)
unset(CMAKE_REQUIRED_FLAGS)
if(FURROW_HAVE_GENERAL_REGS_ONLY)
  set(FURROW_DEVICE_FLAGS -mgeneral-regs-only)
elseif(FURROW_HAVE_SOFT_FLOAT)
  set(FURROW_DEVICE_FLAGS -msoft-float)
else()
  message(STATUS "furrow: no compile-time float ban for device/ here; the float-free check covers it")
endif()
# Gestures take the ban too, but they include hal/'s types (<memory>, <string>), which the
# 32-bit ARM hard-float headers cannot build with it: there they are built without it.
set(furrow_hal_headers_probe
    "#include <cstdint>\n#include <memory>\n#include <optional>\n#include <string>\n#include <vector>\nint main() { return 0; }\n")
set(CMAKE_REQUIRED_FLAGS ${FURROW_DEVICE_FLAGS})
check_cxx_source_compiles("${furrow_hal_headers_probe}" FURROW_HAL_HEADERS_TAKE_FLOAT_BAN)
unset(CMAKE_REQUIRED_FLAGS)
set(FURROW_GESTURE_FLAGS)
if(FURROW_HAL_HEADERS_TAKE_FLOAT_BAN)
  set(FURROW_GESTURE_FLAGS ${FURROW_DEVICE_FLAGS})
endif()

if(FURROW_PORTABLE_ONLY)
  enable_testing()
  add_subdirectory(device)
  add_subdirectory(firmware)
  if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")  # bare metal has no files to read
    add_subdirectory(files)
    add_subdirectory(hal)
    add_subdirectory(calib)
    add_subdirectory(gesture)
    add_subdirectory(host)
  endif()
  add_subdirectory(portable)
  return()
endif()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)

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
# PNG output streams its rows through zlib's deflate (a few rows of memory, whatever the height);
# libpng reads pictures back (tests, tools).
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Eigen3 3.3 NO_MODULE)

add_subdirectory(device)
add_subdirectory(firmware)
add_subdirectory(portable)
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
