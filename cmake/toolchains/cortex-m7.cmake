# A Cortex-M7 microcontroller, bare metal (gcc-arm-none-eabi, newlib-nano from
# libnewlib-arm-none-eabi, the C++ headers of libstdc++-arm-none-eabi-dev): Thumb-2, the FPU
# left unused (soft-float ABI), no exceptions, no RTTI. Builds the portable core and the
# firmware image (firmware/) for QEMU's mps2-an500.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR cortex-m7)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
# No C library start-up to link a test program with: the compiler checks build libraries.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(furrow_cpu_flags "-mcpu=cortex-m7 -mthumb -mfloat-abi=soft")
set(CMAKE_C_FLAGS_INIT "${furrow_cpu_flags}")
set(CMAKE_CXX_FLAGS_INIT
    "${furrow_cpu_flags} -fno-exceptions -fno-rtti -fno-threadsafe-statics -ffunction-sections -fdata-sections")
# Programs link newlib-nano's C library and libgcc only, not libstdc++'s library: the few things
# the core's containers take from it the firmware defines (firmware/startup.cpp), so the
# compiler and the C++ headers (libstdc++-arm-none-eabi-dev) are all that must be installed.
set(CMAKE_EXE_LINKER_FLAGS_INIT "${furrow_cpu_flags} --specs=nano.specs -nostartfiles -nodefaultlibs")
set(CMAKE_CXX_STANDARD_LIBRARIES_INIT "-Wl,--start-group -lc -lgcc -Wl,--end-group")
set(CMAKE_CROSSCOMPILING_EMULATOR "")
