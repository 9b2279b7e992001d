furrow_test(test_ink furrow_ink)
