# Scan to volume: time, peak memory and residual per model and resolution, and the residual of
# an external mesh (CGAL's Poisson output) on the same metric. Driven by bench/scan_bench.sh.
add_executable(bench_scan bench_scan.cpp)
target_link_libraries(bench_scan PRIVATE furrow_scan furrow_warnings)
