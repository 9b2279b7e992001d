add_executable(bench_ink bench_ink.cpp)
target_link_libraries(bench_ink PRIVATE furrow_ink furrow_warnings)
