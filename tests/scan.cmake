# scan/: point files, Wendland RBFs, the octree, normals, the multi-level fit, the voxel grid it
# writes (loaded and ray-marched by the core), the cache, and `furrow volume` run as a program.
furrow_test(test_scan_core furrow_scan Eigen3::Eigen)
furrow_test(test_scan_readers furrow_scan)
furrow_test(test_scan_normals furrow_scan)
furrow_test(test_scan_build furrow_scan furrow_render)
furrow_test(test_scan_cli furrow_scan)
add_dependencies(test_scan_cli furrow)
furrow_test(test_grid_normals furrow_scan)
