# IBM Z Linux, 64-bit and big-endian: every reader and hash must be byte-order safe
# (g++-s390x-linux-gnu, qemu-s390x).
set(CMAKE_SYSTEM_PROCESSOR s390x)
set(FURROW_CROSS_TRIPLE s390x-linux-gnu)
set(FURROW_CROSS_QEMU qemu-s390x)
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross.cmake)
