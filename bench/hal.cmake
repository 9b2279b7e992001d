# Pen input: HID report and evdev frame decoding rates, the HAL's work per sample.
add_executable(bench_hal bench_hal.cpp)
target_link_libraries(bench_hal PRIVATE furrow_hal_import furrow_hal_process furrow_warnings)
