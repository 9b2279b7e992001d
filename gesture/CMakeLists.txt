# Gestures are on the deterministic path: integer and fx arithmetic only, built like the core
# (no floating-point registers), so a float here is a compile error (FURROW_GESTURE_FLAGS: on
# every CPU whose standard headers allow it).
add_library(furrow_gesture STATIC gesture.cpp filter.cpp)
target_include_directories(furrow_gesture PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(furrow_gesture PRIVATE ${FURROW_GESTURE_FLAGS})
target_link_libraries(furrow_gesture PUBLIC furrow_calib furrow_hal PRIVATE furrow_warnings)
