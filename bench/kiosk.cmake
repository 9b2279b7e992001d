# Pen sample to screen through the whole kiosk loop, on each present path and size.
add_executable(bench_kiosk bench_kiosk.cpp)
target_link_libraries(bench_kiosk PRIVATE furrow_host furrow_warnings)
