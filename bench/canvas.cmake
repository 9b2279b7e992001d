add_executable(bench_canvas bench_canvas.cpp)
target_link_libraries(bench_canvas PRIVATE furrow_device furrow_hal_replay furrow_gesture PkgConfig::SDL2 Threads::Threads furrow_warnings)
