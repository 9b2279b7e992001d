furrow_test(test_fixed furrow_fixed)
