# The firmware's scene, for every build (the hosts check its hash), and on a bare-metal ARM
# toolchain (cmake/toolchains/cortex-m7.cmake) the firmware image itself.
add_library(furrow_firmware_scene STATIC scene.cpp)
target_include_directories(furrow_firmware_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(furrow_firmware_scene PRIVATE ${FURROW_DEVICE_FLAGS})
target_link_libraries(furrow_firmware_scene PUBLIC furrow_hatch PRIVATE furrow_warnings)
