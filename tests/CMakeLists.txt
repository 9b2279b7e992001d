find_package(cmocka CONFIG REQUIRED)
# Debian's cmocka 1.1 config sets only CMOCKA_INCLUDE_DIR/CMOCKA_LIBRARIES, no imported target.
if(NOT TARGET cmocka::cmocka)
  add_library(cmocka::cmocka INTERFACE IMPORTED)
  target_include_directories(cmocka::cmocka INTERFACE ${CMOCKA_INCLUDE_DIR})
  target_link_libraries(cmocka::cmocka INTERFACE ${CMOCKA_LIBRARIES})
endif()

set(FURROW_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "The shared real-data folder")
get_filename_component(FURROW_SHARED_DATA "${FURROW_SHARED_DATA}" ABSOLUTE)

# furrow_test(NAME LIBS...): tests/NAME.cpp as a CMocka test under CTest.
function(furrow_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} cmocka::cmocka furrow_warnings)
  # Helpers shared by the tests (and the benchmarks) are included as "tests/support/...".
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    FURROW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FURROW_SHARED_DATA="${FURROW_SHARED_DATA}"
    FURROW_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  # A hang fails its test instead of holding up the whole run.
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "CMOCKA_MESSAGE_OUTPUT=stdout" TIMEOUT 600)
endfunction()

# The tests, by the module they test.

# device/: fixed point, volumes (voxel grids, analytic objects, the seashell, the locator,
# shading normals), the ray marcher, the canvas, ink, hatching, L-systems, Sobol points, the turtle.
furrow_test(test_fixed furrow_fixed)
furrow_test(test_volume furrow_volume)
furrow_test(test_volume_locator furrow_volume)
furrow_test(test_volume_normals furrow_scan)
furrow_test(test_render furrow_render)
furrow_test(test_canvas furrow_canvas)
furrow_test(test_ink furrow_ink furrow_hal_import)
furrow_test(test_hatch furrow_hatch furrow_host)
furrow_test(test_lsystem furrow_lsystem)
furrow_test(test_sobol furrow_sobol)
furrow_test(test_turtle furrow_turtle)
# Strokes walked by the turtle with brushes (device/stroke).
furrow_test(test_stroke furrow_stroke)

# hal/: the .fpen recording and the replay source (and furrow-make-demo's output against the
# committed data/demo.fpen), the HID parser and decoder, the HID backends' reconnect loop, the
# libusb descriptor, the importers, pen processing, the known-tablets files and the pen
# settings, each on the real recordings and descriptors in shared/data.
furrow_test(test_replay furrow_hal_replay furrow_hal_input)
add_dependencies(test_replay furrow-make-demo)
target_compile_definitions(test_replay PRIVATE FURROW_MAKE_DEMO="$<TARGET_FILE:furrow-make-demo>")
furrow_test(test_hid furrow_hal_hid)
furrow_test(test_hid_reconnect furrow_hal_hid)
furrow_test(test_libusb furrow_hal_libusb)
furrow_test(test_import_evemu furrow_hal_import)
furrow_test(test_import furrow_hal_import)
furrow_test(test_process furrow_hal_process furrow_hal_import)
furrow_test(test_tablets furrow_hal_tablets furrow_hal_import)
furrow_test(test_settings furrow_hal_replay furrow_hal_settings furrow_calib furrow_gesture)
# UC-Logic class tablets (Huion, XP-Pen, UGEE...): the HID parser's regression reference on every
# shared/data/hid descriptor, and the vendor modes and pad controls on the real DIGImend streams
# (with `furrow decode` and `furrow devices` run on them).
furrow_test(test_hid_corpus furrow_hal_hid)
furrow_test(test_uclogic furrow_hal_import furrow_hal_tablets)
add_dependencies(test_uclogic furrow)
# The pen's smoothing as data: tablets files, pen settings, sources handing it on.
furrow_test(test_pen_filters furrow_hal_settings furrow_hal_input furrow_hal_replay furrow_hal_tablets furrow_hal_process)

# calib/ and gesture/: the pen-to-screen mapping, stroke segmentation, and the gestures (the 1€
# filter, taps, long presses, buttons, the eraser) on the real recordings.
furrow_test(test_calib furrow_calib)
furrow_test(test_gesture furrow_gesture furrow_hal_replay furrow_hal_import)
furrow_test(test_gestures furrow_gesture furrow_hal_input furrow_hal_tablets furrow_hal_replay furrow_hal_import)

# scan/: point files, Wendland RBFs, the octree, normals, the multi-level fit, the voxel grid it
# writes (loaded and ray-marched by the core), and `furrow volume` run as a program.
furrow_test(test_scan_rbf furrow_scan Eigen3::Eigen)
furrow_test(test_scan_octree furrow_scan)
furrow_test(test_scan_normals furrow_scan)
furrow_test(test_scan_readers furrow_scan)
furrow_test(test_scan_build furrow_scan furrow_render)
furrow_test(test_scan_cli furrow_scan)
add_dependencies(test_scan_cli furrow)

# files/: the one file reader and the atomic writer every module uses.
furrow_test(test_files furrow_files)

# host/: values, models, the session and its background job, the stroke pipeline, PNG output,
# the SDL display (on SDL's dummy/offscreen drivers, no screen needed), the end-to-end golden
# picture, and the furrow command line run as a program (on models, on the real recordings,
# with the pen settings).
furrow_test(test_session furrow_host furrow_scan)
furrow_test(test_png furrow_host PNG::PNG)
furrow_test(test_png_stream furrow_host PNG::PNG)
furrow_test(test_display furrow_display)
# The display losing its screen and getting it back (SDL reset and display events pushed), alone
# and under the kiosk loop.
furrow_test(test_display_reset furrow_host)
furrow_test(test_golden furrow_host)
# What the kiosk draws from a pen: gestures, the turtle, the brushes, skeletons drawn again.
furrow_test(test_drawing furrow_host)
add_dependencies(test_drawing furrow)
# The kiosk between and during visits: turning the object by a drag, the idle watch.
furrow_test(test_kiosk_visitor furrow_host)
# The visitor's tools: the strip, picking, undo, redo, clear, driven by scripted recordings.
furrow_test(test_kiosk_tools furrow_host)
# Every committed action journaled and restored with its undo; several models switched by a tap.
furrow_test(test_kiosk_models furrow_host)
add_dependencies(test_kiosk_models furrow)
furrow_test(test_cli furrow_volume)
add_dependencies(test_cli furrow)
furrow_test(test_cli_input furrow_hal_import)
add_dependencies(test_cli_input furrow)
furrow_test(test_cli_input_settings)
add_dependencies(test_cli_input_settings furrow)
furrow_test(test_cli_files)
add_dependencies(test_cli_files furrow)
# The real kiosk window under Xvfb, photographed: the canvas pixel for pixel (skipped without
# xvfb-run and ImageMagick).
furrow_test(test_kiosk_xvfb furrow_host PNG::PNG)
add_dependencies(test_kiosk_xvfb furrow)
set_tests_properties(test_kiosk_xvfb PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
# The kiosk's journal: written, replayed to the same hash, damaged every way, set aside.
furrow_test(test_journal furrow_host)
furrow_test(test_calibration furrow_host)
add_dependencies(test_calibration furrow)
# ... and the kiosk killed at 50 random moments, restarted on it each time.
furrow_test(test_kiosk_crash furrow_host)
add_dependencies(test_kiosk_crash furrow)
# The visitors' gallery saved at each idle reset, --record-sessions, and `furrow gallery`.
furrow_test(test_gallery furrow_host)
add_dependencies(test_gallery furrow)
# The visitor's input spooled to disk as it arrives: the cap, a flat heap, an unwritable folder,
# a spool a killed kiosk left.
furrow_test(test_visit_spool furrow_host)
# The kiosk under systemd: sd_notify's READY, watchdog pings and status on a socket of the test's.
furrow_test(test_watchdog)
add_dependencies(test_watchdog furrow)

# The include rules of docs/ARCHITECTURE.md, checked on the sources.
furrow_test(test_layering)

# firmware/ and portable/: band-by-band drawing (the firmware's memory bound) against the
# whole-frame path; no floating-point instruction in device/; the reference scenes drawn by the
# portable core alone match the committed pictures (cross builds run the same checks).
furrow_test(test_bands furrow_firmware_scene)
furrow_portable_tests()
