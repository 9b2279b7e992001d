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
