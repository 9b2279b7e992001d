# The firmware's scene, for every build (the hosts check its hash), and on a bare-metal ARM
# toolchain (cmake/toolchains/cortex-m7.cmake) the firmware image itself.
add_library(furrow_firmware_scene STATIC scene.cpp)
target_include_directories(furrow_firmware_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(furrow_firmware_scene PRIVATE ${FURROW_DEVICE_FLAGS})
target_link_libraries(furrow_firmware_scene PUBLIC furrow_hatch PRIVATE furrow_warnings)

if(CMAKE_SYSTEM_NAME STREQUAL "Generic" AND CMAKE_SYSTEM_PROCESSOR STREQUAL "cortex-m7")
  # The image for QEMU's mps2-an500 (docs/FIRMWARE.md): the scene in bands of 16 rows.
  add_executable(furrow-firmware main.cpp board.cpp startup.cpp)
  set_target_properties(furrow-firmware PROPERTIES SUFFIX .elf)
  target_link_libraries(furrow-firmware PRIVATE furrow_firmware_scene furrow_warnings)
  target_link_options(furrow-firmware PRIVATE -T${CMAKE_CURRENT_SOURCE_DIR}/mps2-an500.ld -Wl,--gc-sections
                      -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/furrow-firmware.map)
  set_property(TARGET furrow-firmware APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2-an500.ld)

  # Run on QEMU and compared with the host's hash of the same scene (FURROW_REFERENCE_HASHES).
  find_program(FURROW_SIZE_TOOL arm-none-eabi-size REQUIRED)
  add_test(NAME firmware_on_qemu
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run-qemu $<TARGET_FILE:furrow-firmware> ${FURROW_SIZE_TOOL}
                   ${FURROW_REFERENCE_HASHES})
  set_tests_properties(firmware_on_qemu PROPERTIES TIMEOUT 400)
  # The whole image, C library included, holds no FPU instruction either.
  add_test(NAME firmware_float_free
           COMMAND bash ${PROJECT_SOURCE_DIR}/portable/check-float-free ${CMAKE_SYSTEM_PROCESSOR} ${CMAKE_OBJDUMP}
                   ${CMAKE_NM} $<TARGET_FILE:furrow-firmware>)
endif()
