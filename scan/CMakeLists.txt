# Scattered range data to voxel grids (host-side: doubles, threads, files).
if(NOT TARGET Eigen3::Eigen)
  message(FATAL_ERROR "furrow: the scan module needs Eigen 3.3 or newer (Debian: libeigen3-dev)")
endif()
add_library(furrow_scan STATIC
  readers.cpp
  points.cpp
  octree.cpp
  normals.cpp
  mesh.cpp
  fit.cpp
  voxelize.cpp
  measure.cpp
  build.cpp)
target_include_directories(furrow_scan PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(furrow_scan PUBLIC furrow_volume PRIVATE furrow_files Eigen3::Eigen Threads::Threads furrow_warnings)
