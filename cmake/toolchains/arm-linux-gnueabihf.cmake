# 32-bit ARM Linux (ARMv7, hard-float ABI), little-endian: 32-bit size_t and pointers, 64-bit
# arithmetic done in pairs of registers (g++-arm-linux-gnueabihf, qemu-arm).
set(CMAKE_SYSTEM_PROCESSOR armv7)
set(FURROW_CROSS_TRIPLE arm-linux-gnueabihf)
set(FURROW_CROSS_QEMU qemu-arm)
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross.cmake)
