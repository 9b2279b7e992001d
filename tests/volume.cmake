# Voxel grids and .fvol, analytic objects, the seashell and noise, builtin models, the locator.
furrow_test(test_volume furrow_volume)
furrow_test(test_locator furrow_volume)
