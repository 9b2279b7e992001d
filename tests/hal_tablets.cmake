# UC-Logic class tablets (Huion, XP-Pen, UGEE...): the HID parser's regression reference on the
# real descriptors, and the vendor protocols on the real DIGImend streams.
furrow_test(test_hid_corpus furrow_hal_hid)
