# Pen input: the sample and source types (hal.hpp) and one folder per backend and module.
add_library(furrow_hal INTERFACE)
target_include_directories(furrow_hal INTERFACE ${PROJECT_SOURCE_DIR})

# In dependency order: each folder's library links only folders above it in this list.
add_subdirectory(replay)
add_subdirectory(hid)
add_subdirectory(tablets)
add_subdirectory(evdev)
add_subdirectory(hidapi)
add_subdirectory(libusb)
add_subdirectory(import)
add_subdirectory(process)
add_subdirectory(input)
add_subdirectory(settings)
