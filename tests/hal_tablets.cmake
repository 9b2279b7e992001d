# UC-Logic class tablets (Huion, XP-Pen, UGEE...): the HID parser's regression reference on the
# real descriptors, and the vendor protocols on the real DIGImend streams.
furrow_test(test_hid_corpus furrow_hal_hid)
# The vendor modes and pad controls on the DIGImend streams, and `furrow decode`/`devices` on them.
if(TARGET furrow)
  furrow_test(test_uclogic furrow_hal_import furrow_hal_tablets)
  add_dependencies(test_uclogic furrow)
endif()
