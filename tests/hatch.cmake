furrow_test(test_hatch furrow_hatch)
