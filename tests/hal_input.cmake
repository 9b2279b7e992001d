# Pen input: HID parser and decoder, evdev tablet state machine, importers, pen processing,
# each on the real recordings and descriptors in shared/data.
furrow_test(test_hid furrow_hal_hid)
furrow_test(test_evemu furrow_hal_import)
furrow_test(test_import furrow_hal_import)
furrow_test(test_pen_process furrow_hal_process furrow_hal_import furrow_hal_tablets)
furrow_test(test_libusb_descriptor furrow_hal_libusb)
# The command line on real recordings (needs the furrow program).
if(TARGET furrow)
  furrow_test(test_cli_input)
  add_dependencies(test_cli_input furrow)
endif()
# Pen settings: the configuration file (inih) and the command-line values, and their effect on
# the real recordings through the replay path.
furrow_test(test_pen_settings furrow_hal_replay furrow_hal_settings furrow_calib furrow_gesture)
if(TARGET furrow)
  furrow_test(test_cli_input_settings)
  add_dependencies(test_cli_input_settings furrow)
endif()
# The reconnect loop of the HID device backends, on a stand-in device with a real descriptor.
furrow_test(test_hal_reconnect furrow_hal_hid)
