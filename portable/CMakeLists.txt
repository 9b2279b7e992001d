# The checks that keep the core the same on every CPU (docs/FIRMWARE.md): furrow-scenes draws
# the reference scenes with the portable core alone and prints their hashes, and
# check-float-free disassembles every device/ object for floating-point instructions.
if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
  add_executable(furrow-scenes furrow_scenes.cpp)
  target_link_libraries(furrow-scenes
    PRIVATE furrow_firmware_scene furrow_stroke_feeder furrow_hal_replay furrow_motif_files furrow_warnings)
endif()

# Another machine's `furrow-scenes` output, which this build's must equal (the x86-64 run, for
# a cross build), and the head's .fvol to read (written by the host's fit).
set(FURROW_REFERENCE_HASHES "" CACHE FILEPATH "furrow-scenes output of another machine to compare with")
set(FURROW_HEAD_FVOL "" CACHE FILEPATH "The head's .fvol for furrow-scenes (empty: made by the furrow program)")

# furrow_portable_tests(): this build's tests of the portable core.
function(furrow_portable_tests)
  get_property(modules GLOBAL PROPERTY FURROW_DEVICE_MODULES)
  set(archives)
  foreach(m IN LISTS modules ITEMS furrow_firmware_scene)
    list(APPEND archives $<TARGET_FILE:${m}>)
  endforeach()
  add_test(NAME portable_float_free
           COMMAND bash ${PROJECT_SOURCE_DIR}/portable/check-float-free ${CMAKE_SYSTEM_PROCESSOR} ${CMAKE_OBJDUMP}
                   ${CMAKE_NM} ${archives})
  # The check itself, on this target: it must report the floats of a function that has some
  # (FPU instructions, or soft-float calls on the Cortex-M).
  add_library(furrow_float_sample STATIC ${PROJECT_SOURCE_DIR}/portable/float_sample.cpp)
  target_link_libraries(furrow_float_sample PRIVATE furrow_warnings)
  add_test(NAME portable_float_free_finds_floats
           COMMAND bash ${PROJECT_SOURCE_DIR}/portable/check-float-free ${CMAKE_SYSTEM_PROCESSOR} ${CMAKE_OBJDUMP}
                   ${CMAKE_NM} $<TARGET_FILE:furrow_float_sample>)
  set_tests_properties(portable_float_free_finds_floats PROPERTIES PASS_REGULAR_EXPRESSION
    "check-float-free: [^:]+: ([1-9][0-9]* floating-point instructions and [0-9]+|[0-9]+ floating-point instructions and [1-9][0-9]*) float calls")
  if(NOT TARGET furrow-scenes)
    return()
  endif()
  set(fvol ${FURROW_HEAD_FVOL})
  set(fixture)
  if(NOT fvol AND TARGET furrow)
    set(fvol ${PROJECT_BINARY_DIR}/portable/head.fvol)
    add_test(NAME portable_head_fvol
             COMMAND furrow volume build ${PROJECT_SOURCE_DIR}/data/models/head.off -o ${fvol} -q)
    set_tests_properties(portable_head_fvol PROPERTIES FIXTURES_SETUP portable_head)
    set(fixture portable_head)
  endif()
  set(expect)
  if(FURROW_REFERENCE_HASHES)
    set(expect --expect ${FURROW_REFERENCE_HASHES})
  endif()
  add_test(NAME portable_scenes
           COMMAND furrow-scenes --demo ${PROJECT_SOURCE_DIR}/data/demo.fpen --fvol ${fvol}
                   --motifs ${PROJECT_SOURCE_DIR}/data/motifs --golden ${PROJECT_SOURCE_DIR}/tests/golden ${expect})
  set_tests_properties(portable_scenes PROPERTIES TIMEOUT 900 FIXTURES_REQUIRED "${fixture}")
endfunction()

if(FURROW_PORTABLE_ONLY)
  furrow_portable_tests()
endif()
