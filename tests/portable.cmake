# Band-by-band drawing (the firmware's memory bound) against the whole-frame path.
furrow_test(test_bands furrow_firmware_scene)
