# The .fpen recording: its parser, writer and replay source. POSIX files only, no device
# libraries, so it also builds for the other CPUs the core is checked on (portable/).
add_library(furrow_hal_replay STATIC replay.cpp)
target_include_directories(furrow_hal_replay PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(furrow_hal_replay PRIVATE furrow_warnings)
