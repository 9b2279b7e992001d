# Pen input: the source interface and one folder per backend.
add_subdirectory(replay)
add_library(furrow_hal STATIC hal.cpp)
target_include_directories(furrow_hal PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(furrow_hal PRIVATE furrow_warnings)

# Device backends, the HID parser, importers and pen processing: one folder, one library each.
foreach(dir hid evdev import process tablets hidapi libusb input settings)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
target_link_libraries(furrow_hal PUBLIC furrow_hal_replay furrow_hal_input furrow_hal_settings)
