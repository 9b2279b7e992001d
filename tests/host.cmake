# host/: session glue, PNG output, the SDL display (on SDL's dummy/offscreen drivers, no screen
# needed), the furrow command line, and the end-to-end golden picture.
furrow_test(test_session furrow_host furrow_scan)
furrow_test(test_png furrow_host PNG::PNG)
furrow_test(test_display furrow_display)
furrow_test(test_golden furrow_host)
furrow_test(test_cli furrow_volume)
add_dependencies(test_cli furrow)
# files/: the one file reader and the atomic writer every module uses.
furrow_test(test_files furrow_files)
# The include rules of docs/ARCHITECTURE.md, checked on the sources.
furrow_test(test_layering)
# Strokes walked by the turtle with brushes (device/stroke).
furrow_test(test_stroke furrow_stroke)
# What the kiosk draws from a pen: gestures, the turtle, the brushes, skeletons drawn again.
furrow_test(test_drawing furrow_host)
add_dependencies(test_drawing furrow)
