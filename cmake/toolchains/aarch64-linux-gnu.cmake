# 64-bit ARM Linux, little-endian (g++-aarch64-linux-gnu, qemu-aarch64).
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(FURROW_CROSS_TRIPLE aarch64-linux-gnu)
set(FURROW_CROSS_QEMU qemu-aarch64)
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross.cmake)
