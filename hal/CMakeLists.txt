# Pen input: the sample and source types (hal.hpp) and one folder per backend and module.
add_library(furrow_hal INTERFACE)
target_include_directories(furrow_hal INTERFACE ${PROJECT_SOURCE_DIR})

# A backend built on an optional library: SOURCES when its pkg-config target was found, else
# ABSENT (a source that says the backend is left out), COMMON either way.
function(furrow_pen_backend target)
  cmake_parse_arguments(B "" "FOUND;PACKAGE;MISSING" "SOURCES;ABSENT;COMMON;LINKS" ${ARGN})
  if(${B_FOUND})
    add_library(${target} STATIC ${B_SOURCES} ${B_COMMON})
    target_link_libraries(${target} PRIVATE ${B_PACKAGE})
  else()
    message(STATUS "furrow: ${B_MISSING}")
    add_library(${target} STATIC ${B_ABSENT} ${B_COMMON})
  endif()
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PUBLIC ${B_LINKS} PRIVATE furrow_warnings)
endfunction()

# In dependency order: each folder's library links only folders above it in this list.
add_subdirectory(replay)
# Builds for other CPUs (FURROW_PORTABLE_ONLY) need only the types and the recording format.
if(FURROW_PORTABLE_ONLY)
  return()
endif()
add_subdirectory(hid)
add_subdirectory(tablets)
add_subdirectory(evdev)
add_subdirectory(hidapi)
add_subdirectory(libusb)
add_subdirectory(import)
add_subdirectory(process)
add_subdirectory(input)
add_subdirectory(settings)
