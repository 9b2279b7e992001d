# Benchmarks: never run by CTest; see docs/PERFORMANCE.md for the commands.
file(GLOB furrow_bench_lists ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f IN LISTS furrow_bench_lists)
  include(${f})
endforeach()
