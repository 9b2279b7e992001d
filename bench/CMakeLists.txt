# Benchmarks: never run by CTest; see docs/PERFORMANCE.md for the commands.
add_compile_definitions(FURROW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                        FURROW_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")

# furrow_bench(NAME LIBS...): bench/NAME.cpp as a program in build/bin.
function(furrow_bench name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} furrow_warnings)
  # Helpers shared with the tests are included as "tests/support/...".
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
endfunction()

# Scalar loops on purpose: the core is built without vector registers, so fx, float and double
# are compared as scalar code (bench_fixed), and the fields against their double references
# (bench_volume). bench_volume --preview writes a quick picture.
furrow_bench(bench_fixed furrow_fixed)
target_compile_options(bench_fixed PRIVATE -fno-tree-vectorize -fno-tree-slp-vectorize)
furrow_bench(bench_volume furrow_volume PNG::PNG)
target_compile_options(bench_volume PRIVATE -fno-tree-vectorize -fno-tree-slp-vectorize)
furrow_bench(bench_render furrow_render furrow_host Threads::Threads)
furrow_bench(bench_canvas furrow_device furrow_hal_replay furrow_gesture PkgConfig::SDL2 Threads::Threads)
furrow_bench(bench_ink furrow_ink furrow_hal_import)
furrow_bench(bench_turtle furrow_turtle)
# Turning the object: the coarse frame while dragging and the full frame after release, against
# the full render.
furrow_bench(bench_orbit furrow_host)
# Pen input: HID report and evdev frame decoding rates, the HAL's work per sample.
furrow_bench(bench_hal furrow_hal_import furrow_hal_process)
# Scan to volume: time, peak memory and residual per model and resolution, and the residual of
# an external mesh (CGAL's Poisson output) on the same metric. Driven by bench/scan_bench.sh.
furrow_bench(bench_scan furrow_scan)
# The kiosk's journal: what a finished stroke costs the drawing thread, and the fdatasync it waits
# for on its own thread, beside drawing the stroke.
furrow_bench(bench_journal furrow_host)
# The 1€ filter on the real recordings: jitter and lag against no filter and an exponential one.
furrow_bench(bench_gesture furrow_gesture furrow_hal_input furrow_hal_tablets furrow_hal_process)
# Pen sample to screen through the whole kiosk loop, on each present path and size.
furrow_bench(bench_kiosk furrow_host)
# Writing frames as PNG: furrow's encoder against libpng's simplified API and other settings.
furrow_bench(bench_png furrow_host PNG::PNG)
# Months, not minutes: ten million pen events through the headless kiosk loop with the tools,
# undo and idle resets; resident memory after the first pass and at the end.
furrow_bench(bench_soak furrow_host)
