# The 1€ filter on the real recordings: jitter and lag against no filter and an exponential one.
add_executable(bench_gesture bench_gesture.cpp)
target_include_directories(bench_gesture PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_gesture PRIVATE furrow_gesture furrow_hal_input furrow_hal_tablets furrow_hal_process furrow_warnings)
