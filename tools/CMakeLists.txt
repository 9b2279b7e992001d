# furrow-make-demo writes the bundled demo recording. The file is committed as data/demo.fpen;
# after changing the script, regenerate it with:  cmake --build BUILD --target furrow-update-demo
add_executable(furrow-make-demo make_demo_recording.cpp)
target_link_libraries(furrow-make-demo PRIVATE furrow_hal_replay furrow_fixed furrow_warnings)
add_custom_target(furrow-update-demo
  COMMAND furrow-make-demo ${PROJECT_SOURCE_DIR}/data/demo.fpen
  COMMENT "Regenerating data/demo.fpen"
  VERBATIM)
# furrow-png-diff compares two pictures pixel by pixel (how far a change moved a picture).
add_executable(furrow-png-diff png_diff.cpp)
target_link_libraries(furrow-png-diff PRIVATE PNG::PNG furrow_warnings)
