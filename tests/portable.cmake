# Band-by-band drawing (the firmware's memory bound) against the whole-frame path.
furrow_test(test_bands furrow_firmware_scene)
# No floating-point instruction in device/; the reference scenes drawn by the portable core alone
# match the committed pictures (portable/CMakeLists.txt; cross builds run the same tests).
furrow_portable_tests()
