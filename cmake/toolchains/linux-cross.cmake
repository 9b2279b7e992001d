# Shared part of the cross builds for other Linux CPUs (included by the per-CPU files, which set
# FURROW_CROSS_TRIPLE, FURROW_CROSS_QEMU and CMAKE_SYSTEM_PROCESSOR). Debian's cross compilers
# (g++-TRIPLE) bring the cross C library under /usr/TRIPLE; test programs run under qemu-user
# with it (qemu-CPU -L /usr/TRIPLE). Only the portable core and its checks are built
# (FURROW_PORTABLE_ONLY, the default when cross compiling): no host library is needed.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_C_COMPILER ${FURROW_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${FURROW_CROSS_TRIPLE}-g++)
set(CMAKE_FIND_ROOT_PATH /usr/${FURROW_CROSS_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(CMAKE_CROSSCOMPILING_EMULATOR ${FURROW_CROSS_QEMU} -L /usr/${FURROW_CROSS_TRIPLE})
