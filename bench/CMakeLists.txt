# Benchmarks: never run by CTest; see docs/PERFORMANCE.md for the commands.
add_compile_definitions(FURROW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                        FURROW_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
file(GLOB furrow_bench_lists ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f IN LISTS furrow_bench_lists)
  include(${f})
endforeach()
