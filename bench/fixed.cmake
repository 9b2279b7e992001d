# Scalar loops on purpose: the core is built without vector registers, so fx, float and double
# are compared as scalar code (see bench/bench_fixed.cpp).
add_executable(bench_fixed bench_fixed.cpp)
target_link_libraries(bench_fixed PRIVATE furrow_fixed furrow_warnings)
target_compile_options(bench_fixed PRIVATE -fno-tree-vectorize -fno-tree-slp-vectorize)
