# Field evaluation cost per model against a double reference; --preview writes a quick picture.
add_executable(bench_volume bench_volume.cpp)
target_link_libraries(bench_volume PRIVATE furrow_volume PNG::PNG furrow_warnings)
target_compile_options(bench_volume PRIVATE -fno-tree-vectorize -fno-tree-slp-vectorize)
