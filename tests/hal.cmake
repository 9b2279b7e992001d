# Pen input, the pen-to-screen mapping and stroke segmentation.
furrow_test(test_recording furrow_hal_replay furrow_hal_input)
# test_recording runs furrow-make-demo and compares its output with the committed data/demo.fpen.
add_dependencies(test_recording furrow-make-demo)
target_compile_definitions(test_recording PRIVATE FURROW_MAKE_DEMO="$<TARGET_FILE:furrow-make-demo>")
furrow_test(test_gesture furrow_gesture furrow_hal_replay)
furrow_test(test_calib furrow_calib)
# The pen's smoothing as data: tablets files, pen settings, sources handing it on.
furrow_test(test_pen_filters furrow_hal_settings furrow_hal_input furrow_hal_replay furrow_hal_tablets furrow_hal_process)
# Gestures: the 1€ filter, taps, long presses, buttons, the eraser, on the real recordings.
furrow_test(test_gestures furrow_gesture furrow_hal_input furrow_hal_tablets furrow_hal_replay)
