furrow_test(test_lsystem furrow_lsystem)
furrow_test(test_sobol furrow_sobol)
